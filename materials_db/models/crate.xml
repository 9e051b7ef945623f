<?xml version="1.0" encoding="UTF-8"?>
<model id="crate" name="Wooden crate" class="crate" tags="indoor outdoor">
  <mesh file="meshes/crate.spm"/>
  <slot name="body" tags="wood"/>
</model>
