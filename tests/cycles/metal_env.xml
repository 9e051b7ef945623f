<?xml version="1.0" encoding="UTF-8"?>
<!-- Cycles agreement (docs/cycles-agreement.md), scene (b): rough metal under
     an environment map.  A brushed steel ball (metallic 1, roughness 0.35,
     GGX) beside a pine crate on a pine floor, under the courtyard HDRI. -->
<scenario format="1" name="cycles-metal-env"
          description="Cycles agreement: rough metal under an environment map">
  <sampling samples="1" seed="0" sequence="sobol"/>
  <image width="96" height="72" spp="1" max_bounces="8"/>

  <object name="floor">
    <model ids="table_top"/>
    <material slot="top" ids="pine"/>
    <scale><fixed value="2.5"/></scale>
    <z><fixed value="-0.0625"/></z>
  </object>

  <object name="ball">
    <model ids="ball"/>
    <material slot="surface" ids="steel_brushed"/>
    <y><fixed value="0.15"/></y>
    <z><fixed value="0.44"/></z>
    <scale><fixed value="4"/></scale>
  </object>

  <object name="crate">
    <model ids="crate"/>
    <material slot="body" ids="pine"/>
    <x><fixed value="-0.55"/></x>
    <y><fixed value="-0.6"/></y>
    <z><fixed value="0.3"/></z>
    <yaw><fixed value="-20"/></yaw>
  </object>

  <environment ids="courtyard">
    <rotation><fixed value="200"/></rotation>
  </environment>

  <camera>
    <azimuth><fixed value="0"/></azimuth>
    <elevation><fixed value="18"/></elevation>
    <distance><fixed value="2.6"/></distance>
    <target_z><fixed value="0.35"/></target_z>
    <fov><fixed value="40"/></fov>
  </camera>
</scenario>
