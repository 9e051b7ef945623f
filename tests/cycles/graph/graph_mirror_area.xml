<?xml version="1.0" encoding="UTF-8"?>
<!-- Cycles agreement: an area light seen in mirrors (docs/cycles-agreement.md).
     A sharp mirror ball and a nearly sharp gold-coloured GGX ball (roughness
     0.08) on a checker floor under a 1 m area light overhead and a dim sky:
     Cycles shows the light in the mirror (BSDF rays hit area lights, with MIS
     against light sampling after non-delta bounces), so must we. -->
<scenario format="1" name="cycles-graph-mirror_area"
          description="Cycles agreement: an area light in a mirror">
  <sampling samples="1" seed="0" sequence="sobol"/>
  <image width="96" height="72" spp="1" max_bounces="8"/>
  <object name="floor"><model ids="floor"/></object>
  <object name="mirror">
    <model ids="ball"/>
    <material slot="surface" ids="mirror"/>
    <x><fixed value="-0.45"/></x>
    <z><fixed value="0.4"/></z>
  </object>
  <object name="gloss">
    <model ids="ball"/>
    <material slot="surface" ids="glossy_sharpish"/>
    <x><fixed value="0.5"/></x>
    <y><fixed value="-0.1"/></y>
    <z><fixed value="0.4"/></z>
  </object>
  <environment ids="sky"><rotation><fixed value="0"/></rotation>
    <intensity><fixed value="0.2"/></intensity></environment>
  <light name="panel" type="area">
    <x><fixed value="0.3"/></x><y><fixed value="-0.6"/></y><z><fixed value="2.2"/></z>
    <power><fixed value="300"/></power>
    <size><fixed value="1"/></size>
  </light>
  <camera>
    <azimuth><fixed value="20"/></azimuth>
    <elevation><fixed value="25"/></elevation>
    <distance><fixed value="2.8"/></distance>
    <target_z><fixed value="0.3"/></target_z>
    <fov><fixed value="40"/></fov>
  </camera>
</scenario>
