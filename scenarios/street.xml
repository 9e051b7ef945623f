<?xml version="1.0" encoding="UTF-8"?>
<!-- A street (issue 11): two cars driving along the two lanes of an
     asphalt road (lane centres y = -1.75 and +1.75 m, headings along the
     lane, each car's position along it random), a road sign on the right
     verge and a tire on the left one, under the outdoor HDRIs and a sun.
     The ground is asphalt (materials tagged "asphalt", by the tag rule).
     Every model rests on the ground: z is half its height (models are
     centred on their origin).  The lanes are fixed strips of y here; the
     placement along polylines with spacing checks is issue 11's placement
     work. -->
<scenario format="1" name="street"
          description="Cars, signs and tires along the lanes of an asphalt road">
  <sampling samples="32" seed="5" sequence="sobol-owen"/>
  <order by="environment"/>
  <image width="480" height="270" spp="16" max_bounces="4"/>

  <object name="car_right">
    <model classes="car"/>
    <x><uniform min="-5" max="1"/></x>
    <y><uniform min="-1.95" max="-1.55"/></y>
    <z><fixed value="0.75"/></z>
    <yaw><normal mean="0" stddev="2" min="-6" max="6"/></yaw>
    <material slot="paint" tags="car_paint"/>
    <material slot="*"/>
  </object>

  <object name="car_left">
    <model classes="car"/>
    <x><uniform min="2" max="8"/></x>
    <y><uniform min="1.55" max="1.95"/></y>
    <z><fixed value="0.75"/></z>
    <yaw><normal mean="180" stddev="2" min="174" max="186"/></yaw>
    <material slot="paint" tags="car_paint"/>
    <material slot="*"/>
  </object>

  <object name="sign">
    <model classes="road_sign"/>
    <x><uniform min="-3" max="3"/></x>
    <y><uniform min="-4.6" max="-4.2"/></y>
    <z><fixed value="1.2"/></z>
    <yaw><normal mean="90" stddev="10"/></yaw>
    <material slot="*"/>
  </object>

  <object name="tire">
    <model classes="tire"/>
    <x><uniform min="-2" max="4"/></x>
    <y><uniform min="4" max="5"/></y>
    <z><fixed value="0.11"/></z>
    <yaw><uniform min="0" max="360"/></yaw>
    <material slot="*"/>
  </object>

  <environment tags="outdoor">
    <weight tag="day" value="3"/>
    <rotation><uniform min="0" max="360"/></rotation>
  </environment>

  <ground mode="surface" size="80">
    <material tags="asphalt"/>
  </ground>

  <light name="sun" type="sun">
    <azimuth><uniform min="0" max="360"/></azimuth>
    <elevation><uniform min="15" max="70"/></elevation>
    <strength><uniform min="1.5" max="4"/></strength>
  </light>

  <camera>
    <azimuth><uniform min="-75" max="-20"/></azimuth>
    <elevation><uniform min="6" max="20"/></elevation>
    <distance><uniform min="10" max="14"/></distance>
    <target_x><fixed value="1"/></target_x>
    <target_z><fixed value="0.8"/></target_z>
    <fov><fixed value="50"/></fov>
  </camera>
</scenario>
