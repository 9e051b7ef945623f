<?xml version="1.0" encoding="UTF-8"?>
<model id="tv" name="Television" class="tv" tags="indoor">
  <mesh file="meshes/tv.spm"/>
  <slot name="screen" target="tv_screen"/>
  <slot name="case" tags="metal plastic"/>
  <slot name="chrome" material="chrome"/>
</model>
