<?xml version="1.0" encoding="UTF-8"?>
<material id="grass" name="Grass" kind="universal" tags="grass ground">
  <base_color value="0.07 0.16 0.035"/>
  <metallic value="0"/>
  <roughness value="0.95"/>
  <specular value="0.3"/>
  <ior value="1.45"/>
  <transmission value="0"/>
  <alpha value="1"/>
  <effects accept="icing"/>
</material>
