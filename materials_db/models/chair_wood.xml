<?xml version="1.0" encoding="UTF-8"?>
<model id="chair_wood" name="Wooden chair" class="chair" tags="furniture indoor">
  <mesh file="meshes/chair_wood.spm"/>
  <slot name="seat" tags="fabric wood"/>
  <slot name="backrest" tags="fabric wood"/>
  <slot name="legs" tags="metal wood"/>
</model>
