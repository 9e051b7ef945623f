<?xml version="1.0" encoding="UTF-8"?>
<material id="pine" name="Pine" kind="universal" tags="furniture wood">
  <base_color value="0.62 0.45 0.26"/>
  <metallic value="0"/>
  <roughness value="0.65"/>
  <specular value="0.45"/>
  <ior value="1.45"/>
  <transmission value="0"/>
  <alpha value="1"/>
</material>
