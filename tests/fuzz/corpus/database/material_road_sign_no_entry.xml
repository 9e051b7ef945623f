<?xml version="1.0" encoding="UTF-8"?>
<material id="road_sign_no_entry" name="Road sign: no entry" kind="targeted" targets="road_sign">
  <base_color><texture file="textures/road_sign_face.png" colorspace="srgb"/></base_color>
  <metallic value="0"/>
  <roughness value="0.4"/>
  <specular value="0.6"/>
  <ior value="1.45"/>
  <transmission value="0"/>
  <alpha value="1"/>
  <effects accept="dirt scratches icing"/>
</material>
