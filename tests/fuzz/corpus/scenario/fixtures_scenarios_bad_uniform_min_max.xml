<?xml version="1.0" encoding="UTF-8"?>
<scenario format="1" name="uniform-min-max">
  <sampling samples="4"/>
  <camera>
    <azimuth><uniform min="0" max="360"/></azimuth>
    <elevation><uniform min="60" max="10"/></elevation>
  </camera>
</scenario>
