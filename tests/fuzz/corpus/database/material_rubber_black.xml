<?xml version="1.0" encoding="UTF-8"?>
<material id="rubber_black" name="Black rubber" kind="both" tags="rubber" targets="tire">
  <base_color value="0.025 0.025 0.025"/>
  <metallic value="0"/>
  <roughness value="0.8"/>
  <specular value="0.3"/>
  <ior value="1.45"/>
  <transmission value="0"/>
  <alpha value="1"/>
  <effects accept="dirt"/>
</material>
