<?xml version="1.0" encoding="UTF-8"?>
<material id="asphalt" name="Asphalt" kind="universal" tags="asphalt ground road">
  <base_color value="0.06 0.06 0.065"/>
  <metallic value="0"/>
  <roughness value="0.85"/>
  <specular value="0.4"/>
  <ior value="1.45"/>
  <transmission value="0"/>
  <alpha value="1"/>
  <effects accept="dirt icing"/>
</material>
