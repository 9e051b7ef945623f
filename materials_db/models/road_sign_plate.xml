<?xml version="1.0" encoding="UTF-8"?>
<model id="road_sign_plate" name="Road sign plate" class="road_sign" tags="outdoor street">
  <mesh file="meshes/road_sign_plate.spm"/>
  <slot name="face" target="road_sign"/>
</model>
