<?xml version="1.0" encoding="UTF-8"?>
<scenario format="1" name="restart-nonmodel">
  <sampling samples="4" restart="camera.fov"/>
  <object name="obj">
    <model classes="crate"/>
  </object>
  <camera>
    <fov><uniform min="30" max="60"/></fov>
  </camera>
</scenario>
