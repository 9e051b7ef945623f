<?xml version="1.0" encoding="UTF-8"?>
<!-- The car example of the paper, section 3.1 (Figure 3): cars rendered in
     HDR environments, every randomized parameter bound to one coordinate.
       x0, x1  the view of the car: the vertical angle (camera elevation,
               0..70 degrees) and the horizontal one (the car's yaw, 0..360)
       x2      the body color, from a palette (tabular: more black and grey)
       x6      which car paint (roughness, clear coat) the color is applied to
       x3      the environment map
       x4      the environment's rotation about the vertical axis
       x5      the car model
       x7...   the car's other parts (windows, tires, trim), slot="*"
     Samples are grouped by (x3, x5) so that consecutive frames share the
     loaded environment map and model.  The training split sees the vertical
     angles 25, 50 and 70 degrees only; the test split checks 10, 30 and 60. -->
<scenario format="1" name="car-hdri"
          description="Cars in HDR environments: the paper's scene-sampling example">
  <sampling samples="256" seed="2022" sequence="sobol-owen"/>
  <order by="environment car.model"/>
  <image width="640" height="480" spp="64"/>

  <object name="car">
    <model coord="5" classes="car"/>
    <yaw coord="1"><uniform min="0" max="360"/></yaw>
    <material slot="paint" coord="6" tags="car_paint">
      <palette mode="override" coord="2">
        <color name="black" rgb="0.01 0.01 0.01" weight="3"/>
        <color name="grey" rgb="0.18 0.18 0.19" weight="3"/>
        <color name="silver" rgb="0.55 0.56 0.58" weight="2"/>
        <color name="white" rgb="0.8 0.8 0.8" weight="2"/>
        <color name="red" rgb="0.45 0.02 0.02" weight="1"/>
        <color name="blue" rgb="0.02 0.06 0.3" weight="1"/>
      </palette>
    </material>
  <material slot="*"/>
  </object>

  <environment coord="3" tags="outdoor">
    <rotation coord="4"><uniform min="0" max="360"/></rotation>
  </environment>

  <camera>
    <azimuth><fixed value="0"/></azimuth>
    <elevation coord="0"><uniform min="0" max="70"/></elevation>
    <distance><fixed value="7"/></distance>
    <fov><fixed value="45"/></fov>
  </camera>

  <split name="train" samples="192" pool="train">
    <override param="camera.elevation"><choice values="25 50 70"/></override>
  </split>
  <split name="test" samples="64" pool="test">
    <override param="camera.elevation"><choice values="10 30 60"/></override>
  </split>

  <variant name="grey-cars" description="the same samples with every car grey">
    <override param="car.material.paint" ids="car_paint_white">
      <palette mode="override">
        <color name="grey" rgb="0.18 0.18 0.19"/>
      </palette>
    </override>
  </variant>
</scenario>
