<?xml version="1.0" encoding="UTF-8"?>
<material id="plastic_matte_black" name="Matte black plastic" kind="universal" tags="plastic">
  <base_color value="0.02 0.02 0.02"/>
  <metallic value="0"/>
  <roughness value="0.75"/>
  <specular value="0.5"/>
  <ior value="1.46"/>
  <transmission value="0"/>
  <alpha value="1"/>
</material>
