<?xml version="1.0" encoding="UTF-8"?>
<scenario format="1" name="duplicate-split">
  <sampling samples="4"/>
  <camera>
    <fov><uniform min="30" max="60"/></fov>
  </camera>
  <split name="train" samples="8"/>
  <split name="val" samples="2"/>
  <split name="train" samples="4"/>
</scenario>
