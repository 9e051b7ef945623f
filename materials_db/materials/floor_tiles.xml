<?xml version="1.0" encoding="UTF-8"?>
<material id="floor_tiles" name="Floor tiles" kind="universal" tags="floor ground tiles">
  <base_color value="0.7 0.68 0.64"><texture file="textures/checker.png" colorspace="srgb" scale="0.5 0.5"/></base_color>
  <metallic value="0"/>
  <roughness value="0.3"/>
  <specular value="0.5"/>
  <ior value="1.45"/>
  <transmission value="0"/>
  <alpha value="1"/>
  <effects accept="dirt"/>
</material>
