<?xml version="1.0" encoding="UTF-8"?>
<model id="cup" name="Cup" class="cup" tags="indoor kitchen">
  <mesh file="meshes/cup.spm"/>
  <slot name="vessel" tags="ceramic glass"/>
</model>
