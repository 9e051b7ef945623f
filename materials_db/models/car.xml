<?xml version="1.0" encoding="UTF-8"?>
<model id="car" name="Car" class="car" tags="outdoor street vehicle">
  <mesh file="meshes/car.spm"/>
  <slot name="paint" tags="car_paint"/>
  <slot name="windows" tags="glass"/>
  <slot name="tires" target="tire"/>
  <slot name="trim" tags="chrome plastic"/>
</model>
