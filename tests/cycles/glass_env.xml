<?xml version="1.0" encoding="UTF-8"?>
<!-- Cycles agreement (docs/cycles-agreement.md), scene (c): glass under an
     environment map.  A clear glass ball (the ball model scaled to 0.72 m;
     transmission 1, IOR 1.5,
     roughness 0: delta reflection and refraction, total internal reflection
     inside) with a pine crate behind it, seen partly through it, under the
     courtyard HDRI.  No floor: a diffuse floor around the glass would be lit
     mostly by caustics, whose noise (in both renderers) would swamp the
     comparison at a reasonable spp. -->
<scenario format="1" name="cycles-glass-env"
          description="Cycles agreement: glass under an environment map">
  <sampling samples="1" seed="0" sequence="sobol"/>
  <image width="96" height="72" spp="1" max_bounces="8"/>

  <object name="glass">
    <model ids="ball"/>
    <material slot="surface" ids="glass_clear"/>
    <y><fixed value="0.2"/></y>
    <z><fixed value="0.37"/></z>
    <scale><fixed value="3.2727"/></scale>
  </object>

  <object name="crate">
    <model ids="crate"/>
    <material slot="body" ids="pine"/>
    <x><fixed value="-1.6"/></x>
    <y><fixed value="-0.25"/></y>
    <z><fixed value="0.3"/></z>
    <yaw><fixed value="15"/></yaw>
  </object>

  <environment ids="courtyard">
    <rotation><fixed value="300"/></rotation>
  </environment>

  <camera>
    <azimuth><fixed value="0"/></azimuth>
    <elevation><fixed value="20"/></elevation>
    <distance><fixed value="2.8"/></distance>
    <target_z><fixed value="0.3"/></target_z>
    <fov><fixed value="40"/></fov>
  </camera>
</scenario>
