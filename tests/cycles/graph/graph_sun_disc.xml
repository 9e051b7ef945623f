<?xml version="1.0" encoding="UTF-8"?>
<!-- Cycles agreement: a wide sun seen in a mirror (docs/cycles-agreement.md, "The sun's disc").
     A 60-degree sun reflected by a sharp mirror floor fills most of the picture: BSDF rays after
     the delta bounce see the sun's disc, whose radiance Cycles 3.4 spreads uniformly over a disc
     of radius tan(angle / 2) one unit away (1 / cos^3 of the angle from its centre: 20 % darker
     at the centre, 24 % brighter at the rim than uniform per solid angle at this size); a
     car-paint ball (Diffuse + GGX Glossy) on the mirror is lit by the same sun (light sampling
     and BSDF rays, MIS). -->
<scenario format="1" name="cycles-graph-sun_disc"
          description="Cycles agreement: a wide sun in a mirror">
  <sampling samples="1" seed="0" sequence="sobol"/>
  <image width="96" height="72" spp="1" max_bounces="8"/>
  <object name="floor">
    <model ids="stage"/>
    <material slot="top" ids="mirror"/>
  </object>
  <object name="ball">
    <model ids="ball"/>
    <material slot="surface" ids="car_paint"/>
    <x><fixed value="0.9"/></x>
    <y><fixed value="-0.9"/></y>
    <z><fixed value="0.4"/></z>
  </object>
  <light name="sun" type="sun">
    <azimuth><fixed value="200"/></azimuth>
    <elevation><fixed value="45"/></elevation>
    <strength><fixed value="3"/></strength>
    <angle><fixed value="60"/></angle>
  </light>
  <camera>
    <azimuth><fixed value="20"/></azimuth>
    <elevation><fixed value="45"/></elevation>
    <distance><fixed value="3"/></distance>
    <target_z><fixed value="0"/></target_z>
    <fov><fixed value="80"/></fov>
  </camera>
</scenario>
