<?xml version="1.0" encoding="UTF-8"?>
<material id="plastic_white" name="White plastic" kind="universal" tags="plastic">
  <base_color value="0.8 0.8 0.78"/>
  <metallic value="0"/>
  <roughness value="0.35"/>
  <specular value="0.5"/>
  <ior value="1.46"/>
  <transmission value="0"/>
  <alpha value="1"/>
</material>
