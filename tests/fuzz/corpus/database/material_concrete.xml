<?xml version="1.0" encoding="UTF-8"?>
<material id="concrete" name="Concrete" kind="universal" tags="concrete stone">
  <base_color value="0.42 0.41 0.39"/>
  <metallic value="0"/>
  <roughness value="0.92"/>
  <specular value="0.35"/>
  <ior value="1.45"/>
  <transmission value="0"/>
  <alpha value="1"/>
  <effects accept="dirt icing"/>
</material>
