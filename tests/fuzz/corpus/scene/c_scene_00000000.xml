<?xml version="1.0" encoding="UTF-8"?>
<scene format="1" scenario="car-hdri" database="synthpipe default" index="0" split="test">
  <sample sequence="sobol-owen" seed="2022" point="192" dimensions="11">0.7294768060091883 0.8197061105165631 0.10517378500662744 0.822633768664673 0.22754103457555175 0.5382396501954645 0.17054756684228778 0.6560774359386414 0.4099574852734804 0.5201215110719204 0.513479565968737</sample>
  <parameters>
    <param name="car.model" coord="5" u="0.5382396501954645" value="car" candidate="0"/>
    <param name="car.yaw" coord="1" u="0.8197061105165631" value="295.0941997859627"/>
    <param name="car.material.paint" coord="6" u="0.17054756684228778"/>
    <param name="car.material.paint.color" coord="2" u="0.10517378500662744" value="0.01 0.01 0.01" candidate="0" label="black"/>
    <param name="car.material.*" coord="7" u="0.6560774359386414"/>
    <param name="environment" coord="3" u="0.822633768664673" value="sunrise" candidate="4"/>
    <param name="environment.rotation" coord="4" u="0.22754103457555175" value="81.91477244719863"/>
    <param name="camera.azimuth" coord="8" u="0.4099574852734804" value="0"/>
    <param name="camera.elevation" coord="0" u="0.7294768060091883" value="60"/>
    <param name="camera.distance" coord="9" u="0.5201215110719204" value="7"/>
    <param name="camera.fov" coord="10" u="0.513479565968737" value="45"/>
  </parameters>
  <image width="640" height="480" spp="64" max_bounces="8"/>
  <camera projection="perspective" fov="45">
    <position>3.500000000000001 0 6.06217782649107</position>
    <target>0 0 0</target>
    <up>-0.8660254037844386 0 0.5000000000000001</up>
    <matrix>0 -0.8660254037844386 0.5000000000000001 3.500000000000001 1 0 0 0 0 0.5000000000000001 0.8660254037844386 6.06217782649107 0 0 0 1</matrix>
  </camera>
  <environment id="sunrise" file="hdri/sunrise.exr" rotation="81.91477244719863" intensity="1"/>
  <object name="car" instance="1" model="car" class="car" class_id="6">
    <mesh file="meshes/car.spm"/>
    <transform>0.42410774727759004 0.9056117372799051 0 0 -0.9056117372799051 0.42410774727759004 0 0 0 0 1 0 0 0 0 1</transform>
    <slot name="paint" material="car_paint_blue" rule="car.material.paint" u="0.17054756684228778" candidate="0">
      <base_color value="0.01 0.01 0.01"/>
      <metallic value="0"/>
      <roughness value="0.12"/>
      <specular value="0.8"/>
      <ior value="1.45"/>
      <transmission value="0"/>
      <emission color="0 0 0" strength="0"/>
      <alpha value="1"/>
      <normal strength="1"/>
    </slot>
    <slot name="windows" material="glass_clear" rule="car.material.*" u="0.6783822001889348" candidate="0">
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
    <slot name="tires" material="rubber_black" rule="car.material.*" u="0.34543909411877394" candidate="0">
      <base_color value="0.025 0.025 0.025"/>
      <metallic value="0"/>
      <roughness value="0.8"/>
      <specular value="0.3"/>
      <ior value="1.45"/>
      <transmission value="0"/>
      <emission color="0 0 0" strength="0"/>
      <alpha value="1"/>
      <normal strength="1"/>
    </slot>
    <slot name="trim" material="chrome" rule="car.material.*" u="0.029482385143637657" candidate="0">
      <base_color value="0.55 0.56 0.55"/>
      <metallic value="1"/>
      <roughness value="0.05"/>
      <specular value="0.5"/>
      <ior value="1.45"/>
      <transmission value="0"/>
      <emission color="0 0 0" strength="0"/>
      <alpha value="1"/>
      <normal strength="1"/>
    </slot>
  </object>
</scene>
