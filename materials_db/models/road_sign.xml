<?xml version="1.0" encoding="UTF-8"?>
<model id="road_sign" name="Road sign on a pole" class="road_sign" tags="outdoor street">
  <mesh file="meshes/road_sign.spm"/>
  <slot name="face" target="road_sign"/>
  <slot name="pole" tags="aluminium steel"/>
</model>
