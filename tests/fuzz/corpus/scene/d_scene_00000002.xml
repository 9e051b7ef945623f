<?xml version="1.0" encoding="UTF-8"?>
<scene format="1" scenario="default" database="synthpipe default" index="2">
  <sample sequence="sobol-owen" seed="1" point="2" dimensions="11">0.5714596442412585 0.22683879337273538 0.34027801896445453 0.407805098220706 0.4214493196923286 0.6110535019543022 0.8888498542364687 0.42101298784837127 0.1965005057863891 0.7131248852238059 0.32494075084105134</sample>
  <parameters>
    <param name="object.model" coord="0" u="0.5714596442412585" value="road_sign_plate" candidate="7"/>
    <param name="object.yaw" coord="1" u="0.22683879337273538" value="81.66196561418474"/>
    <param name="object.material.*" coord="2" u="0.34027801896445453"/>
    <param name="environment" coord="3" u="0.407805098220706" value="interior" candidate="3"/>
    <param name="environment.rotation" coord="4" u="0.4214493196923286" value="151.7217550892383"/>
    <param name="environment.intensity" coord="5" u="0.6110535019543022" value="1.1664358804967343"/>
    <param name="camera.azimuth" coord="6" u="0.8888498542364687" value="319.9859475251287"/>
    <param name="camera.elevation" coord="7" u="0.42101298784837127" value="18.00697310801965"/>
    <param name="camera.distance" coord="8" u="0.1965005057863891" value="2.7947507586795837"/>
    <param name="camera.target_z" coord="9" u="0.7131248852238059" value="0.2"/>
    <param name="camera.fov" coord="10" u="0.32494075084105134" value="40"/>
  </parameters>
  <image width="320" height="240" spp="32" max_bounces="8"/>
  <camera projection="perspective" fov="40">
    <position>2.035620415545464 -1.7089392985272205 1.0639489573487044</position>
    <target>0 0 0.2</target>
    <up>-0.23676067471875187 0.19876476885513855 0.9510189007420855</up>
    <matrix>0.6429754719091144 -0.23676067471875187 0.7283727928952131 2.035620415545464 0.7658867687349427 0.19876476885513855 -0.6114818264991297 -1.7089392985272205 0 0.9510189007420855 0.3091327391773885 1.0639489573487044 0 0 0 1</matrix>
  </camera>
  <environment id="interior" file="hdri/interior.exr" rotation="151.7217550892383" intensity="1.1664358804967343"/>
  <object name="object" instance="1" model="road_sign_plate" class="road_sign" class_id="7">
    <mesh file="meshes/road_sign_plate.spm"/>
    <transform>0.1450130413620827 -0.9894297437589588 0 0 0.9894297437589588 0.1450130413620827 0 0 0 0 1 0 0 0 0 1</transform>
    <slot name="face" material="road_sign_no_entry" rule="object.material.*" u="0.9420250712428242" candidate="1">
      <base_color value="1 1 1"><texture file="textures/road_sign_face.png" colorspace="srgb" scale="1 1" offset="0 0" rotation="0"/></base_color>
      <metallic value="0"/>
      <roughness value="0.4"/>
      <specular value="0.6"/>
      <ior value="1.45"/>
      <transmission value="0"/>
      <emission color="0 0 0" strength="0"/>
      <alpha value="1"/>
      <normal strength="1"/>
    </slot>
  </object>
</scene>
