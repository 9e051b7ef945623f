<?xml version="1.0" encoding="UTF-8"?>
<material id="walnut" name="Walnut" kind="universal" tags="furniture wood">
  <base_color value="0.16 0.09 0.05"/>
  <metallic value="0"/>
  <roughness value="0.45"/>
  <specular value="0.5"/>
  <ior value="1.45"/>
  <transmission value="0"/>
  <alpha value="1"/>
</material>
