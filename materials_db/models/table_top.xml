<?xml version="1.0" encoding="UTF-8"?>
<model id="table_top" name="Table top" class="table" tags="furniture indoor">
  <mesh file="meshes/table_top.spm"/>
  <slot name="top" tags="wood"/>
  <support name="top" min="-0.6 -0.6" max="0.6 0.6" z="0.025"/>
</model>
