<?xml version="1.0" encoding="UTF-8"?>
<model id="ball" name="Ball" class="ball" tags="indoor outdoor toy">
  <mesh file="meshes/ball.spm"/>
  <slot name="surface" tags="glass metal plastic rubber"/>
</model>
