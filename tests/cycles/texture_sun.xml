<?xml version="1.0" encoding="UTF-8"?>
<!-- Cycles agreement (docs/cycles-agreement.md), scene (d): textured surfaces
     under a sun, no environment (a black world).  A table top of oak planks
     (wood grain texture, UV scale 2), a "no entry" road sign plate lying on
     it (a plane) and a book lying on its back (its cover texture is not symmetric,
     so a flipped or turned UV shows), lit by a 0.53-degree sun. -->
<scenario format="1" name="cycles-texture-sun"
          description="Cycles agreement: textured plane under a sun">
  <sampling samples="1" seed="0" sequence="sobol"/>
  <image width="96" height="72" spp="1" max_bounces="8"/>

  <object name="table">
    <model ids="table_top"/>
    <material slot="top" ids="oak_planks"/>
    <z><fixed value="-0.025"/></z>
  </object>

  <object name="sign">
    <model ids="road_sign_plate"/>
    <material slot="face" ids="road_sign_no_entry"/>
    <x><fixed value="0.1"/></x>
    <y><fixed value="-0.2"/></y>
    <z><fixed value="0.002"/></z>
    <yaw><fixed value="10"/></yaw>
  </object>

  <object name="book">
    <model ids="book"/>
    <material slot="cover" ids="book_cover_blue_cloth"/>
    <material slot="pages" ids="paper_white"/>
    <x><fixed value="-0.1"/></x>
    <y><fixed value="0.33"/></y>
    <z><fixed value="0.0175"/></z>
    <yaw><fixed value="-25"/></yaw>
  </object>

  <light name="sun" type="sun" color="1 0.97 0.92">
    <azimuth><fixed value="120"/></azimuth>
    <elevation><fixed value="40"/></elevation>
    <strength><fixed value="3"/></strength>
    <angle><fixed value="0.53"/></angle>
  </light>

  <camera>
    <azimuth><fixed value="20"/></azimuth>
    <elevation><fixed value="45"/></elevation>
    <distance><fixed value="2.2"/></distance>
    <target_z><fixed value="0.05"/></target_z>
    <fov><fixed value="40"/></fov>
  </camera>
</scenario>
