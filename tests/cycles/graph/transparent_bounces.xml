<?xml version="1.0" encoding="UTF-8"?>
<!-- Cycles agreement: Transparent passes are not bounces (Cycles 3.4's
     transparent_bounce, docs/renderer.md).  With max_bounces 2, a camera ray
     goes through both sides of a 70 % Transparent ball (transparent_layers)
     to the floor, which still takes its direct light and one bounce; a
     second ball's diffuse grey is its Light Path Transparent Depth
     (transparent_depth).  Counting the passes as bounces (before) left the
     floor behind the first ball black: rel_mad 24 %, bias -24 %. -->
<scenario format="1" name="cycles-graph-transparent_bounces"
          description="Cycles agreement: Transparent passes and the bounce limit">
  <sampling samples="1" seed="0" sequence="sobol"/>
  <image width="64" height="48" spp="1" max_bounces="2"/>
  <object name="floor"><model ids="floor"/></object>
  <object name="layers">
    <model ids="ball"/>
    <material slot="surface" ids="transparent_layers"/>
    <x><fixed value="-0.3"/></x>
    <z><fixed value="0.4"/></z>
  </object>
  <object name="depth">
    <model ids="ball"/>
    <material slot="surface" ids="transparent_depth"/>
    <x><fixed value="0.45"/></x>
    <y><fixed value="-0.2"/></y>
    <z><fixed value="0.4"/></z>
  </object>
  <environment ids="sky"><rotation><fixed value="0"/></rotation></environment>
  <camera>
    <azimuth><fixed value="20"/></azimuth>
    <elevation><fixed value="25"/></elevation>
    <distance><fixed value="2.6"/></distance>
    <target_z><fixed value="0.35"/></target_z>
    <fov><fixed value="40"/></fov>
  </camera>
</scenario>
