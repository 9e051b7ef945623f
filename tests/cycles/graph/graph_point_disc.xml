<?xml version="1.0" encoding="UTF-8"?>
<!-- Cycles agreement: a point light with a large radius (docs/cycles-agreement.md).
     Cycles 3.4 makes a point light of radius r a disc of radius r facing the
     shading point, sampled over its area and hit by BSDF rays (MIS): a 0.5 m
     light 1.5 m above the floor casts the soft shadow of a matte ball, and a
     nearly sharp GGX ball (roughness 0.08) shows the disc in its highlight. -->
<scenario format="1" name="cycles-graph-point_disc"
          description="Cycles agreement: a point light of radius 0.5 m">
  <sampling samples="1" seed="0" sequence="sobol"/>
  <image width="96" height="72" spp="1" max_bounces="8"/>
  <object name="floor"><model ids="floor"/></object>
  <object name="matte">
    <model ids="ball"/>
    <material slot="surface" ids="matte_white"/>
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
    <intensity><fixed value="0.1"/></intensity></environment>
  <light name="bulb" type="point">
    <x><fixed value="0.4"/></x><y><fixed value="-0.7"/></y><z><fixed value="1.5"/></z>
    <power><fixed value="200"/></power>
    <radius><fixed value="0.5"/></radius>
  </light>
  <camera>
    <azimuth><fixed value="20"/></azimuth>
    <elevation><fixed value="25"/></elevation>
    <distance><fixed value="2.8"/></distance>
    <target_z><fixed value="0.3"/></target_z>
    <fov><fixed value="40"/></fov>
  </camera>
</scenario>
