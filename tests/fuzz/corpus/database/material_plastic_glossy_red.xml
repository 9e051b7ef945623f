<?xml version="1.0" encoding="UTF-8"?>
<material id="plastic_glossy_red" name="Glossy red plastic" kind="universal" tags="plastic">
  <base_color value="0.55 0.02 0.02"/>
  <metallic value="0"/>
  <roughness value="0.15"/>
  <specular value="0.5"/>
  <ior value="1.46"/>
  <transmission value="0"/>
  <alpha value="1"/>
</material>
