<?xml version="1.0" encoding="UTF-8"?>
<scenario format="1" name="sun-power">
  <sampling samples="4"/>
  <light name="sun" type="sun">
    <elevation><uniform min="10" max="80"/></elevation>
    <power><fixed value="100"/></power>
  </light>
</scenario>
