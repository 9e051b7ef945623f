<?xml version="1.0" encoding="UTF-8"?>
<material id="steel_brushed" name="Brushed steel" kind="universal" tags="furniture metal steel">
  <base_color value="0.56 0.57 0.58"/>
  <metallic value="1"/>
  <roughness value="0.35"/>
  <specular value="0.5"/>
  <ior value="1.45"/>
  <transmission value="0"/>
  <alpha value="1"/>
  <effects accept="dirt rust scratches"/>
</material>
