<?xml version="1.0" encoding="UTF-8"?>
<material id="ceramic_glazed_white" name="Glazed white ceramic" kind="universal" tags="ceramic">
  <base_color value="0.85 0.85 0.83"/>
  <metallic value="0"/>
  <roughness value="0.08"/>
  <specular value="0.5"/>
  <ior value="1.5"/>
  <transmission value="0"/>
  <alpha value="1"/>
</material>
