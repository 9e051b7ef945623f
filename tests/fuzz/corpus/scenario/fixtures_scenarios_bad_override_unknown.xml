<?xml version="1.0" encoding="UTF-8"?>
<scenario format="1" name="override-unknown">
  <sampling samples="4"/>
  <camera>
    <fov><uniform min="30" max="60"/></fov>
  </camera>
  <variant name="narrow">
    <override param="camera.fov"><fixed value="30"/></override>
    <override param="camera.distance"><fixed value="3"/></override>
  </variant>
</scenario>
