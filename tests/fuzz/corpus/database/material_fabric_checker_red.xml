<?xml version="1.0" encoding="UTF-8"?>
<material id="fabric_checker_red" name="Red checked fabric" kind="universal" tags="fabric furniture">
  <base_color value="0.75 0.12 0.1"><texture file="textures/checker.png" colorspace="srgb" scale="4 4"/></base_color>
  <metallic value="0"/>
  <roughness value="0.95"/>
  <specular value="0.25"/>
  <ior value="1.45"/>
  <transmission value="0"/>
  <alpha value="1"/>
</material>
