<?xml version="1.0" encoding="UTF-8"?>
<material id="chrome" name="Chrome" kind="universal" tags="chrome metal">
  <base_color value="0.55 0.56 0.55"/>
  <metallic value="1"/>
  <roughness value="0.05"/>
  <specular value="0.5"/>
  <ior value="1.45"/>
  <transmission value="0"/>
  <alpha value="1"/>
  <effects accept="dirt rust scratches"/>
</material>
