<?xml version="1.0" encoding="UTF-8"?>
<!-- A street (issue 11): one to three cars on each of the two lanes of an
     asphalt road (lane centres y = -1.75 and +1.75 m, traffic on the right,
     headings along the lanes), road signs along the right verge facing the
     traffic, and tires lying on the left verge, placed without overlaps and
     resting on the ground, under the outdoor HDRIs and a sun.  The ground's
     material is drawn from the materials tagged "asphalt".  The camera looks
     at the group from the right side of the road, resampled until every
     annotated object is in the frame and at least 20 % visible. -->
<scenario format="1" name="street"
          description="Cars, signs and tires along the lanes of an asphalt road">
  <sampling samples="32" seed="5" sequence="sobol-owen"/>
  <order by="environment"/>
  <image width="480" height="270" spp="16" max_bounces="4"/>

  <object name="car_right" max="3">
    <model classes="car"/>
    <count><choice values="1 2 3"/></count>
    <yaw><normal mean="0" stddev="2" min="-6" max="6"/></yaw>
    <place spacing="1.5"><polyline points="-14 -1.75 14 -1.75" width="0.4"/></place>
    <material slot="paint" tags="car_paint"/>
    <material slot="*"/>
  </object>

  <object name="car_left" max="3">
    <model classes="car"/>
    <count><choice values="1 2 3"/></count>
    <yaw><normal mean="0" stddev="2" min="-6" max="6"/></yaw>
    <place spacing="1.5"><polyline points="14 1.75 -14 1.75" width="0.4"/></place>
    <material slot="paint" tags="car_paint"/>
    <material slot="*"/>
  </object>

  <object name="sign" max="2">
    <model classes="road_sign"/>
    <yaw><normal mean="90" stddev="10" min="60" max="120"/></yaw>
    <place spacing="2"><polyline points="-12 -4.4 12 -4.4" width="0.3"/></place>
    <material slot="*"/>
  </object>

  <object name="tire" max="3">
    <model classes="tire"/>
    <count><choice values="0 1 2 3"/></count>
    <yaw><uniform min="0" max="360"/></yaw>
    <place spacing="0.2" heading="free"><polyline points="-10 4.5 10 4.5" width="1"/></place>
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

  <camera aim="group">
    <azimuth><uniform min="-80" max="-30"/></azimuth>
    <elevation><uniform min="6" max="20"/></elevation>
    <distance><uniform min="16" max="22"/></distance>
    <target_z><fixed value="0"/></target_z>
    <fov><fixed value="50"/></fov>
    <framing inside="true" visible="0.2" attempts="12"/>
  </camera>
</scenario>
