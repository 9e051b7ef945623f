<?xml version="1.0" encoding="UTF-8"?>
<scene format="1" scenario="default" database="synthpipe default" index="1">
  <sample sequence="sobol-owen" seed="1" point="1" dimensions="11">0.9260070307645947 0.9539582198485732 0.6238377247937024 0.5540663041174412 0.10192986996844411 0.7710649974178523 0.29282727907411754 0.12416339037008584 0.3707332671619952 0.7997688718605787 0.05252489820122719</sample>
  <parameters>
    <param name="object.model" coord="0" u="0.9260070307645947" value="tv_screen_panel" candidate="12"/>
    <param name="object.yaw" coord="1" u="0.9539582198485732" value="343.42495914548635"/>
    <param name="object.material.*" coord="2" u="0.6238377247937024"/>
    <param name="environment" coord="3" u="0.5540663041174412" value="night" candidate="4"/>
    <param name="environment.rotation" coord="4" u="0.10192986996844411" value="36.69475318863988"/>
    <param name="environment.intensity" coord="5" u="0.7710649974178523" value="1.4561207476545828"/>
    <param name="camera.azimuth" coord="6" u="0.29282727907411754" value="105.41782046668231"/>
    <param name="camera.elevation" coord="7" u="0.12416339037008584" value="8.455769770682897"/>
    <param name="camera.distance" coord="8" u="0.3707332671619952" value="3.0560999007429928"/>
    <param name="camera.target_z" coord="9" u="0.7997688718605787" value="0.2"/>
    <param name="camera.fov" coord="10" u="0.05252489820122719" value="40"/>
  </parameters>
  <image width="320" height="240" spp="32" max_bounces="8"/>
  <camera projection="perspective" fov="40">
    <position>-0.803650432811224 2.91409402570289 0.6493869096072873</position>
    <target>0 0 0.2</target>
    <up>0.03909302496087317 -0.14175410829635454 0.9891296720756656</up>
    <matrix>-0.964012762794939 0.03909302496087317 -0.26296602169838823 -0.803650432811224 -0.2658559631990011 -0.14175410829635454 0.9535336279401145 2.91409402570289 0 0.9891296720756656 0.14704588338163727 0.6493869096072873 0 0 0 1</matrix>
  </camera>
  <environment id="night" file="hdri/night.exr" rotation="36.69475318863988" intensity="1.4561207476545828"/>
  <object name="object" instance="1" model="tv_screen_panel" class="tv" class_id="3">
    <mesh file="meshes/tv_screen_panel.spm"/>
    <transform>0.9584469348908287 0.2852708765338228 0 0 -0.2852708765338228 0.9584469348908287 0 0 0 0 1 0 0 0 0 1</transform>
    <slot name="screen" material="tv_screen_test_pattern" rule="object.material.*" u="0.7508000410161912" candidate="1">
      <base_color value="0.02 0.02 0.02"/>
      <metallic value="0"/>
      <roughness value="0.1"/>
      <specular value="0.5"/>
      <ior value="1.45"/>
      <transmission value="0"/>
      <emission color="1 1 1" strength="2"><texture file="textures/checker.png" colorspace="srgb" scale="1 1" offset="0 0" rotation="0"/></emission>
      <alpha value="1"/>
      <normal strength="1"/>
    </slot>
  </object>
</scene>
