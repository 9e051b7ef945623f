<?xml version="1.0" encoding="UTF-8"?>
<scenario format="1" name="duplicate-light">
  <sampling samples="4"/>
  <light name="key" type="sun">
    <elevation><uniform min="10" max="80"/></elevation>
  </light>
  <light name="key" type="point">
    <power><fixed value="100"/></power>
  </light>
</scenario>
