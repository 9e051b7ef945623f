<?xml version="1.0" encoding="UTF-8"?>
<scenario format="1" name="dists" description="every distribution and selection">
  <sampling samples="16" seed="42" sequence="sobol-owen"/>
  <image width="320" height="200" spp="16" max_bounces="4"/>
  <object name="car">
    <model classes="car ball" tags="street outdoor"><weight id="car" value="2"/><weight class="car" value="0.5"/><weight tag="street" value="3"/></model>
    <yaw><uniform min="-10" max="350"/></yaw>
    <scale><loguniform min="0.5" max="2"/></scale>
    <material slot="paint" tags="car_paint" ids="car_paint_red car_paint_blue">
      <palette tolerance="0.2">
        <color name="black" rgb="0.01 0.02 0.03" weight="3"/>
        <color rgb="0.5 0.5 0.5"/>
      </palette>
    </material>
    <material slot="*" tags="metal"><palette mode="filter" tolerance="0.3"><color rgb="0.9 0.9 0.9"/></palette></material>
  </object>
  <environment ids="forest city" tags="outdoor">
    <weight id="city" value="4"/>
    <rotation><normal mean="180" stddev="30"/></rotation>
    <intensity><normal mean="1" stddev="0.25" min="0.5" max="1.5"/></intensity>
  </environment>
  <light name="sun" type="sun" color="1 0.9 0.8">
    <elevation><choice values="15 30 45 60"/></elevation>
    <azimuth><tabular values="0 90 180" weights="1 2 0.5"/></azimuth>
  </light>
  <light name="lamp" type="point"><power><fixed value="750"/></power><radius><uniform min="0.05" max="0.2"/></radius></light>
  <camera>
    <fov><fixed value="45"/></fov>
  </camera>
  <effect name="dirt" type="dirt"><amount><uniform min="0" max="0.8"/></amount></effect>
  <param name="post.noise"><loguniform min="0.001" max="0.1"/></param>
</scenario>
