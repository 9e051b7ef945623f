<?xml version="1.0" encoding="UTF-8"?>
<material id="tire_worn" name="Worn tire rubber" kind="targeted" targets="tire">
  <base_color value="0.04 0.04 0.04"/>
  <metallic value="0"/>
  <roughness value="0.9"/>
  <specular value="0.25"/>
  <ior value="1.45"/>
  <transmission value="0"/>
  <alpha value="1"/>
  <effects accept="dirt"/>
</material>
