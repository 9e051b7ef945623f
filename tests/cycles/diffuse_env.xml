<?xml version="1.0" encoding="UTF-8"?>
<!-- Cycles agreement (docs/cycles-agreement.md), scene (a): diffuse-ish
     objects under an environment map.  A pine crate and a white plastic ball
     on a pine floor, lit only by the courtyard HDRI turned by 60 degrees (a
     wrong rotation sign or equirectangular orientation shows up at once). -->
<scenario format="1" name="cycles-diffuse-env"
          description="Cycles agreement: diffuse objects under an environment map">
  <sampling samples="1" seed="0" sequence="sobol"/>
  <image width="96" height="72" spp="1" max_bounces="8"/>

  <object name="floor">
    <model ids="table_top"/>
    <material slot="top" ids="pine"/>
    <scale><fixed value="2.5"/></scale>
    <z><fixed value="-0.0625"/></z>
  </object>

  <object name="crate">
    <model ids="crate"/>
    <material slot="body" ids="pine"/>
    <x><fixed value="-0.1"/></x>
    <y><fixed value="-0.4"/></y>
    <z><fixed value="0.3"/></z>
    <yaw><fixed value="25"/></yaw>
  </object>

  <object name="ball">
    <model ids="ball"/>
    <material slot="surface" ids="plastic_white"/>
    <x><fixed value="0.1"/></x>
    <y><fixed value="0.45"/></y>
    <z><fixed value="0.275"/></z>
    <scale><fixed value="2.5"/></scale>
  </object>

  <environment ids="courtyard">
    <rotation><fixed value="60"/></rotation>
  </environment>

  <camera>
    <azimuth><fixed value="10"/></azimuth>
    <elevation><fixed value="22"/></elevation>
    <distance><fixed value="3"/></distance>
    <target_z><fixed value="0.25"/></target_z>
    <fov><fixed value="40"/></fov>
  </camera>
</scenario>
