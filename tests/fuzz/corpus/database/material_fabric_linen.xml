<?xml version="1.0" encoding="UTF-8"?>
<material id="fabric_linen" name="Linen" kind="universal" tags="fabric furniture">
  <base_color value="0.55 0.48 0.38"/>
  <metallic value="0"/>
  <roughness value="0.9"/>
  <specular value="0.3"/>
  <ior value="1.45"/>
  <transmission value="0"/>
  <alpha value="1"/>
</material>
