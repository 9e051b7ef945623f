<?xml version="1.0" encoding="UTF-8"?>
<scenario format="1" name="ordering">
  <sampling samples="200" seed="8" sequence="sobol-owen"/>
  <!-- no order -->
  <object name="obj">
    <model classes="crate ball cup book"/>
    <yaw><uniform min="0" max="360"/></yaw>
    <material slot="*"/>
  </object>
  <environment ids="studio city forest"/>
  <camera>
    <fov><choice values="50 30"/></fov>
    <azimuth><uniform min="0" max="360"/></azimuth>
  </camera>
</scenario>
