<?xml version="1.0" encoding="UTF-8"?>
<scene format="1" scenario="default" database="synthpipe default" index="0">
  <sample sequence="sobol-owen" seed="1" point="0" dimensions="11">0.44922769512049854 0.33006843994371593 0.0937691533472389 0.14928856026381254 0.8173981739673764 0.1799929451663047 0.6052996593061835 0.8577017234638333 0.8626504621934146 0.26829573628492653 0.5567662829998881</sample>
  <parameters>
    <param name="object.model" coord="0" u="0.44922769512049854" value="cup" candidate="5"/>
    <param name="object.yaw" coord="1" u="0.33006843994371593" value="118.82463837973773"/>
    <param name="object.material.*" coord="2" u="0.0937691533472389"/>
    <param name="environment" coord="3" u="0.14928856026381254" value="courtyard" candidate="1"/>
    <param name="environment.rotation" coord="4" u="0.8173981739673764" value="294.2633426282555"/>
    <param name="environment.intensity" coord="5" u="0.1799929451663047" value="0.6417066728106233"/>
    <param name="camera.azimuth" coord="6" u="0.6052996593061835" value="217.90787735022604"/>
    <param name="camera.elevation" coord="7" u="0.8577017234638333" value="30.70050555988594"/>
    <param name="camera.distance" coord="8" u="0.8626504621934146" value="3.793975693290122"/>
    <param name="camera.target_z" coord="9" u="0.26829573628492653" value="0.2"/>
    <param name="camera.fov" coord="10" u="0.5567662829998881" value="40"/>
  </parameters>
  <image width="320" height="240" spp="32" max_bounces="8"/>
  <camera projection="perspective" fov="40">
    <position>-2.5739073313207292 -2.004300583427725 2.1370162060036932</position>
    <target>0 0 0.2</target>
    <up>0.4028241553963119 0.3136790046226426 0.8598477666937305</up>
    <matrix>0.614393682068903 0.4028241553963119 -0.6784195628540377 -2.5739073313207292 -0.7889996219478281 0.3136790046226426 -0.5282850353976841 -2.004300583427725 0 0.8598477666937305 0.5105505049569571 2.1370162060036932 0 0 0 1</matrix>
  </camera>
  <environment id="courtyard" file="hdri/courtyard.exr" rotation="294.2633426282555" intensity="0.6417066728106233"/>
  <object name="object" instance="1" model="cup" class="cup" class_id="4">
    <mesh file="meshes/cup.spm"/>
    <transform>-0.48213045969 -0.8760994349040007 0 0 0.8760994349040007 -0.48213045969 0 0 0 0 1 0 0 0 0 1</transform>
    <slot name="vessel" material="glass_clear" rule="object.material.*" u="0.9060060726478696" candidate="1">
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
  </object>
</scene>
