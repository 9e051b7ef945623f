<?xml version="1.0" encoding="UTF-8"?>
<material id="brass" name="Brass" kind="universal" tags="brass metal">
  <base_color value="0.91 0.78 0.42"/>
  <metallic value="1"/>
  <roughness value="0.3"/>
  <specular value="0.5"/>
  <ior value="1.45"/>
  <transmission value="0"/>
  <alpha value="1"/>
  <effects accept="dirt rust scratches"/>
</material>
