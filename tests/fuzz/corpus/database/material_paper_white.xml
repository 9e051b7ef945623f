<?xml version="1.0" encoding="UTF-8"?>
<material id="paper_white" name="White paper" kind="universal" tags="paper">
  <base_color value="0.82 0.8 0.74"/>
  <metallic value="0"/>
  <roughness value="0.85"/>
  <specular value="0.3"/>
  <ior value="1.45"/>
  <transmission value="0"/>
  <alpha value="1"/>
</material>
