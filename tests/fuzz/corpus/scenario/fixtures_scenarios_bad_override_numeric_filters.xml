<?xml version="1.0" encoding="UTF-8"?>
<scenario format="1" name="override-numeric-filters">
  <sampling samples="4"/>
  <camera>
    <fov><uniform min="30" max="60"/></fov>
  </camera>
  <variant name="v">
    <override param="camera.fov" ids="wide"/>
  </variant>
</scenario>
