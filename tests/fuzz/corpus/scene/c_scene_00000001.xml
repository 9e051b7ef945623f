<?xml version="1.0" encoding="UTF-8"?>
<scene format="1" scenario="car-hdri" database="synthpipe default" index="1" split="test">
  <sample sequence="sobol-owen" seed="2022" point="193" dimensions="11">0.24204285978339612 0.3637427722569555 0.630872264271602 0.024392699589952826 0.7347695666830987 0.1998085780069232 0.7256298293359578 0.27119720284827054 0.9695026010740548 0.3786515111569315 0.2688767306972295</sample>
  <parameters>
    <param name="car.model" coord="5" u="0.1998085780069232" value="car" candidate="0"/>
    <param name="car.yaw" coord="1" u="0.3637427722569555" value="130.94739801250398"/>
    <param name="car.material.paint" coord="6" u="0.7256298293359578"/>
    <param name="car.material.paint.color" coord="2" u="0.630872264271602" value="0.55 0.56 0.58" candidate="2" label="silver"/>
    <param name="car.material.*" coord="7" u="0.27119720284827054"/>
    <param name="environment" coord="3" u="0.024392699589952826" value="city" candidate="0"/>
    <param name="environment.rotation" coord="4" u="0.7347695666830987" value="264.5170440059155"/>
    <param name="camera.azimuth" coord="8" u="0.9695026010740548" value="0"/>
    <param name="camera.elevation" coord="0" u="0.24204285978339612" value="10"/>
    <param name="camera.distance" coord="9" u="0.3786515111569315" value="7"/>
    <param name="camera.fov" coord="10" u="0.2688767306972295" value="45"/>
  </parameters>
  <image width="640" height="480" spp="64" max_bounces="8"/>
  <camera projection="perspective" fov="45">
    <position>6.893654271085456 0 1.2155372436685123</position>
    <target>0 0 0</target>
    <up>-0.17364817766693033 0 0.984807753012208</up>
    <matrix>0 -0.17364817766693033 0.984807753012208 6.893654271085456 1 0 0 0 0 0.984807753012208 0.17364817766693033 1.2155372436685123 0 0 0 1</matrix>
  </camera>
  <environment id="city" file="hdri/city.exr" rotation="264.5170440059155" intensity="1"/>
  <object name="car" instance="1" model="car" class="car" class_id="6">
    <mesh file="meshes/car.spm"/>
    <transform>-0.6553658704350374 -0.7553115753574321 0 0 0.7553115753574321 -0.6553658704350374 0 0 0 0 1 0 0 0 0 1</transform>
    <slot name="paint" material="car_paint_white" rule="car.material.paint" u="0.7256298293359578" candidate="2">
      <base_color value="0.55 0.56 0.58"/>
      <metallic value="0"/>
      <roughness value="0.1"/>
      <specular value="0.8"/>
      <ior value="1.45"/>
      <transmission value="0"/>
      <emission color="0 0 0" strength="0"/>
      <alpha value="1"/>
      <normal strength="1"/>
    </slot>
    <slot name="windows" material="glass_clear" rule="car.material.*" u="0.2935019670985639" candidate="0">
      <base_color value="1 1 1"/>
      <metallic value="0"/>
      <roughness value="0"/>
      <specular value="0.5"/>
      <ior value="1.5"/>
      <transmission value="1"/>
      <emission color="0 0 0" strength="0"/>
      <alpha value="1"/>
      <normal strength="1"/>
    </slot>
    <slot name="tires" material="tire_worn" rule="car.material.*" u="0.960558861028403" candidate="1">
      <base_color value="0.04 0.04 0.04"/>
      <metallic value="0"/>
      <roughness value="0.9"/>
      <specular value="0.25"/>
      <ior value="1.45"/>
      <transmission value="0"/>
      <emission color="0 0 0" strength="0"/>
      <alpha value="1"/>
      <normal strength="1"/>
    </slot>
    <slot name="trim" material="plastic_matte_black" rule="car.material.*" u="0.6446021520532668" candidate="2">
      <base_color value="0.02 0.02 0.02"/>
      <metallic value="0"/>
      <roughness value="0.75"/>
      <specular value="0.5"/>
      <ior value="1.46"/>
      <transmission value="0"/>
      <emission color="0 0 0" strength="0"/>
      <alpha value="1"/>
      <normal strength="1"/>
    </slot>
  </object>
</scene>
