<?xml version="1.0" encoding="UTF-8"?>
<model id="chair_cafe" name="Cafe chair" class="chair" tags="furniture indoor outdoor">
  <mesh file="meshes/chair_cafe.spm"/>
  <slot name="seat" tags="fabric wood"/>
  <slot name="backrest" tags="fabric wood"/>
  <slot name="frame" tags="metal wood"/>
</model>
