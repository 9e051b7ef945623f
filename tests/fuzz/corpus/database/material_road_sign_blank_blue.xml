<?xml version="1.0" encoding="UTF-8"?>
<material id="road_sign_blank_blue" name="Road sign: blank blue" kind="targeted" targets="road_sign">
  <base_color value="0.01 0.1 0.4"/>
  <metallic value="0"/>
  <roughness value="0.4"/>
  <specular value="0.6"/>
  <ior value="1.45"/>
  <transmission value="0"/>
  <alpha value="1"/>
  <effects accept="dirt scratches icing"/>
</material>
