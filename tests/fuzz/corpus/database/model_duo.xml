<?xml version="1.0" encoding="UTF-8"?>
<model id="duo" class="duo">
  <primitive shape="cube" size="1"/>
  <slot name="left" tags="plastic"/>
  <slot name="right" tags="plastic"/>
  <slot name="trim" tags="metal"/>
  <slot name="bolt" material="bolt"/>
</model>
