<?xml version="1.0" encoding="UTF-8"?>
<!-- Cycles agreement (docs/cycles-agreement.md), the shadow catcher (issue
     11): a wooden crate and a chrome ball resting on a shadow catcher under
     the courtyard HDRI and a sun.  Compared: the Shadow Catcher pass (light
     on the catcher with the objects / without them), which Cycles computes
     from its split shadow-catcher path (ViewLayer.Shadow Catcher in both
     EXRs). -->
<scenario format="1" name="cycles-shadow-catcher"
          description="Cycles agreement: shadow catcher pass">
  <sampling samples="1" seed="0" sequence="sobol"/>
  <image width="96" height="72" spp="1" max_bounces="8"/>

  <object name="crate">
    <model ids="crate"/>
    <material slot="body" ids="pine"/>
    <x><fixed value="-0.3"/></x>
    <z><fixed value="0.3"/></z>
    <yaw><fixed value="20"/></yaw>
  </object>

  <object name="ball">
    <model ids="ball"/>
    <material slot="surface" ids="chrome"/>
    <x><fixed value="0.45"/></x>
    <y><fixed value="0.35"/></y>
    <z><fixed value="0.11"/></z>
  </object>

  <environment ids="courtyard">
    <rotation><fixed value="60"/></rotation>
  </environment>

  <ground mode="catcher" size="20"/>

  <light name="sun" type="sun">
    <azimuth><fixed value="150"/></azimuth>
    <elevation><fixed value="35"/></elevation>
    <strength><fixed value="3"/></strength>
    <angle><fixed value="2"/></angle>
  </light>

  <camera>
    <azimuth><fixed value="10"/></azimuth>
    <elevation><fixed value="40"/></elevation>
    <distance><fixed value="3"/></distance>
    <target_z><fixed value="0.1"/></target_z>
    <fov><fixed value="45"/></fov>
  </camera>
</scenario>
