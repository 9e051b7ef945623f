<?xml version="1.0" encoding="UTF-8"?>
<material id="aluminium" name="Aluminium" kind="universal" tags="aluminium metal">
  <base_color value="0.91 0.92 0.92"/>
  <metallic value="1"/>
  <roughness value="0.25"/>
  <specular value="0.5"/>
  <ior value="1.45"/>
  <transmission value="0"/>
  <alpha value="1"/>
  <effects accept="dirt rust scratches"/>
</material>
