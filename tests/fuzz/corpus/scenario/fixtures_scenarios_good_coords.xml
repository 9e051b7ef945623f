<?xml version="1.0" encoding="UTF-8"?>
<!-- Explicit and automatic coordinates: explicit ones are reserved first
     (even when declared later in the file), the others take the lowest free
     coordinate in document order; fixed parameters bind one too. -->
<scenario format="1" name="coords">
  <sampling samples="8" seed="5" sequence="random"/>
  <object name="obj">
    <model classes="crate"/>
    <pitch coord="1"><uniform min="0" max="70"/></pitch>
    <yaw><uniform min="0" max="360"/></yaw>
    <material slot="*" coord="4"/>
    <scale><fixed value="1"/></scale>
  </object>
  <camera>
    <fov><fixed value="40"/></fov>
    <azimuth coord="9"><uniform min="0" max="360"/></azimuth>
  </camera>
  <param name="user.a"><fixed value="1"/></param>
  <param name="user.b" coord="2"><uniform min="0" max="1"/></param>
</scenario>
