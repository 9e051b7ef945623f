<?xml version="1.0" encoding="UTF-8"?>
<material id="glass_clear" name="Clear glass" kind="universal" tags="glass">
  <base_color value="1 1 1"/>
  <metallic value="0"/>
  <roughness value="0"/>
  <specular value="0.5"/>
  <ior value="1.5"/>
  <transmission value="1"/>
  <alpha value="1"/>
  <effects accept="dirt icing"/>
</material>
