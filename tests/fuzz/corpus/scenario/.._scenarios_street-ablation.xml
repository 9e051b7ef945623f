<?xml version="1.0" encoding="UTF-8"?>
<!-- A street scene with a car, a road sign and a tire, for ablation studies
     (paper, section 2.6: "almost the same" datasets).  The variants keep
     every sample and every other value bit-identical and change one thing:
     no-sun switches the sun off, fixed-sign always shows the same sign,
     no-dirt switches the procedural dirt off (on every slot whose material
     accepts dirt in the database) and light-dirt fixes its amount low. -->
<scenario format="1" name="street-ablation"
          description="Street objects with ablation variants">
  <sampling samples="128" seed="11" sequence="sobol-owen"/>
  <order by="environment"/>
  <image width="640" height="360" spp="64"/>

  <object name="car">
    <model classes="car"/>
    <yaw><uniform min="0" max="360"/></yaw>
    <material slot="paint" tags="car_paint"/>
  <material slot="*"/>
  </object>
  <object name="sign">
    <model classes="road_sign"/>
    <x><uniform min="-3" max="-2"/></x>
    <y><uniform min="1" max="2"/></y>
    <z><fixed value="1.2"/></z>
    <yaw><normal mean="90" stddev="15"/></yaw>
    <material slot="*"/>
  </object>
  <object name="tire">
    <model classes="tire"/>
    <x><uniform min="2" max="3"/></x>
    <material slot="*"/>
  </object>

  <environment tags="outdoor">
    <weight tag="day" value="3"/>
    <rotation><uniform min="0" max="360"/></rotation>
  </environment>
  <light name="sun" type="sun">
    <azimuth><uniform min="0" max="360"/></azimuth>
    <elevation><uniform min="10" max="80"/></elevation>
    <strength><uniform min="1" max="4"/></strength>
  </light>
  <camera>
    <azimuth><uniform min="-30" max="30"/></azimuth>
    <elevation><uniform min="3" max="15"/></elevation>
    <distance><uniform min="8" max="12"/></distance>
    <fov><fixed value="55"/></fov>
  </camera>
  <effect name="dirt" type="dirt">
    <amount><uniform min="0" max="0.8"/></amount>
  </effect>

  <variant name="no-sun"><set param="light.sun.strength" value="0"/></variant>
  <variant name="fixed-sign"><override param="sign.model" ids="road_sign_plate"/></variant>
  <variant name="no-dirt"><disable effect="dirt"/></variant>
  <variant name="light-dirt"><set param="effect.dirt.amount" value="0.1"/></variant>
</scenario>
