<?xml version="1.0" encoding="UTF-8"?>
<model id="table" name="Table" class="table" tags="furniture indoor">
  <mesh file="meshes/table.spm"/>
  <slot name="top" tags="wood"/>
  <slot name="legs" tags="metal wood"/>
  <support name="top" min="-0.6 -0.4" max="0.6 0.4" z="0.385"/>
</model>
