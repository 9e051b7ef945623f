<?xml version="1.0" encoding="UTF-8"?>
<material id="oak_planks" name="Oak planks" kind="universal" tags="furniture wood">
  <base_color><texture file="textures/wood_grain_albedo.png" colorspace="srgb" scale="2 2"/></base_color>
  <metallic value="0"/>
  <roughness value="0.55"/>
  <specular value="0.5"/>
  <ior value="1.45"/>
  <transmission value="0"/>
  <alpha value="1"/>
</material>
