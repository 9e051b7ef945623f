<?xml version="1.0" encoding="UTF-8"?>
<model id="tire" name="Tire" class="tire" tags="outdoor street">
  <mesh file="meshes/tire.spm"/>
  <slot name="tread" target="tire"/>
</model>
