<?xml version="1.0" encoding="UTF-8"?>
<material id="beacon_light_orange" name="Orange beacon light" kind="fixed">
  <base_color value="1 0.35 0.02"/>
  <metallic value="0"/>
  <roughness value="0.3"/>
  <specular value="0.5"/>
  <ior value="1.45"/>
  <transmission value="0"/>
  <emission color="1 0.35 0.02" strength="8"/>
  <alpha value="1"/>
  <effects accept=""/>
</material>
