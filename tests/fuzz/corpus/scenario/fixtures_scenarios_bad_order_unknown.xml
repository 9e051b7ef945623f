<?xml version="1.0" encoding="UTF-8"?>
<scenario format="1" name="order-unknown">
  <sampling samples="4"/>
  <order by="camera.fov camera.zoom"/>
  <camera>
    <fov><uniform min="30" max="60"/></fov>
  </camera>
</scenario>
