<?xml version="1.0" encoding="UTF-8"?>
<scene format="1" scenario="effects-ablation" database="synthpipe default" index="1">
  <sample sequence="sobol-owen" seed="53" point="1" dimensions="35">0.10076182940974832 0.9180418814066797 0.40890895132906735 0.6525622392073274 0.22477852646261454 0.5001438437029719 0.17252001934684813 0.5862982214894146 0.4070519239176065 0.23194026038981974 0.9393946321215481 0.045289314119145274 0.24488463904708624 0.6466306752990931 0.2069585274439305 0.10798034025356174 0.4309787389356643 0.5349067044444382 0.19467257848009467 0.4408220595214516 0.36689623072743416 0.8006324851885438 0.6431001161690801 0.48987771570682526 0.7041812313254923 0.2281671471428126 0.32642218307591975 0.1859573780093342 0.3619408479426056 0.036272735334932804 0.8785878317430615 0.6219955221749842 0.23116988968104124 0.6740652003791183 0.5142399277538061</sample>
  <parameters>
    <param name="car.model" coord="0" u="0.10076182940974832" value="car" candidate="0"/>
    <param name="car.yaw" coord="1" u="0.9180418814066797" value="16.72167525626719"/>
    <param name="car.material.paint" coord="2" u="0.40890895132906735"/>
    <param name="car.material.*" coord="3" u="0.6525622392073274"/>
    <param name="crate.model" coord="4" u="0.22477852646261454" value="crate" candidate="0"/>
    <param name="crate.x" coord="5" u="0.5001438437029719" value="0.9001438437029718"/>
    <param name="crate.y" coord="6" u="0.17252001934684813" value="-2.496487988391891"/>
    <param name="crate.z" coord="7" u="0.5862982214894146" value="-0.45"/>
    <param name="crate.yaw" coord="8" u="0.4070519239176065" value="36.63467315258458"/>
    <param name="crate.material.*" coord="9" u="0.23194026038981974"/>
    <param name="ball.model" coord="10" u="0.9393946321215481" value="ball" candidate="0"/>
    <param name="ball.x" coord="11" u="0.045289314119145274" value="-1.5547106858808548"/>
    <param name="ball.y" coord="12" u="0.24488463904708624" value="2.122442319523543"/>
    <param name="ball.z" coord="13" u="0.6466306752990931" value="-0.42"/>
    <param name="ball.scale" coord="14" u="0.2069585274439305" value="3"/>
    <param name="ball.material.*" coord="15" u="0.10798034025356174"/>
    <param name="environment" coord="16" u="0.4309787389356643" value="forest" candidate="2"/>
    <param name="environment.rotation" coord="17" u="0.5349067044444382" value="192.56641359999776"/>
    <param name="camera.azimuth" coord="18" u="0.19467257848009467" value="-36.63929058238864"/>
    <param name="camera.elevation" coord="19" u="0.4408220595214516" value="18.224661785643548"/>
    <param name="camera.distance" coord="20" u="0.36689623072743416" value="7.733792461454868"/>
    <param name="camera.target_z" coord="21" u="0.8006324851885438" value="-0.3"/>
    <param name="camera.fov" coord="22" u="0.6431001161690801" value="50"/>
    <param name="effect.dirt.on" coord="23" u="0.48987771570682526" value="1"/>
    <param name="effect.dirt.amount" coord="24" u="0.7041812313254923" value="0.5929268619278446"/>
    <param name="effect.dirt.scale" coord="25" u="0.2281671471428126" value="0.0803573248357598"/>
    <param name="effect.dirt.contrast" coord="26" u="0.32642218307591975" value="0.49585330984555187"/>
    <param name="effect.dirt.seed" coord="27" u="0.1859573780093342" value="18595.73780093342"/>
    <param name="effect.dirt.extent-max" coord="28" u="0.3619408479426056" value="0.553358593559824"/>
    <param name="effect.rust.amount" coord="29" u="0.036272735334932804" value="0.22539091473445297"/>
    <param name="effect.rust.scale" coord="30" u="0.8785878317430615" value="0.08225011923947959"/>
    <param name="effect.scratches.amount" coord="31" u="0.6219955221749842" value="0.3731973133049905"/>
    <param name="effect.scratches.angle" coord="32" u="0.23116988968104124" value="41.61058014258742"/>
    <param name="effect.icing.on" coord="33" u="0.6740652003791183" value="0"/>
    <param name="effect.icing.amount" coord="34" u="0.5142399277538061" value="0.457119963876903"/>
  </parameters>
  <image width="320" height="240" spp="32" max_bounces="8"/>
  <camera projection="perspective" fov="50">
    <position>5.89436895648175 -4.383819382041111 2.118695530107311</position>
    <target>0 0 -0.3</target>
    <up>-0.2509482483670228 0.18663775600115462 0.9498375254096758</up>
    <matrix>0.5967752668400318 -0.2509482483670228 0.7621576329930259 5.89436895648175 0.8024084252349355 0.18663775600115462 -0.5668395426810346 -4.383819382041111 0 0.9498375254096758 0.31274378542766196 2.118695530107311 0 0 0 1</matrix>
  </camera>
  <environment id="forest" file="hdri/forest.exr" rotation="192.56641359999776" intensity="1"/>
  <object name="car" instance="1" model="car" class="car" class_id="6">
    <mesh file="meshes/car.spm"/>
    <transform>0.9577137165057403 -0.28772284792272307 0 0 0.28772284792272307 0.9577137165057403 0 0 0 0 1 0 0 0 0 1</transform>
    <slot name="paint" material="car_paint_red" rule="car.material.paint" u="0.40890895132906735" candidate="1">
      <base_color value="0.45 0.01 0.01"/>
      <metallic value="0"/>
      <roughness value="0.12"/>
      <specular value="0.8"/>
      <ior value="1.45"/>
      <transmission value="0"/>
      <emission color="0 0 0" strength="0"/>
      <alpha value="1"/>
      <normal strength="1"/>
      <effect type="dirt" amount="0.5929268619278446" scale="0.0803573248357598" contrast="0.49585330984555187" seed="522360291" color-variation="0.2" space="object" extent-min="0" extent-max="0.553358593559824" color="0.1 0.075 0.05" angle="0"/>
      <effect type="scratches" amount="0.3731973133049905" scale="0.05" contrast="0.5" seed="2500149522" color-variation="0.2" space="object" extent-min="0" extent-max="1" color="0.6 0.6 0.6" angle="41.61058014258742"/>
    </slot>
    <slot name="windows" material="glass_clear" rule="car.material.*" u="0.6748670034576207" candidate="0">
      <base_color value="1 1 1"/>
      <metallic value="0"/>
      <roughness value="0"/>
      <specular value="0.5"/>
      <ior value="1.5"/>
      <transmission value="1"/>
      <emission color="0 0 0" strength="0"/>
      <alpha value="1"/>
      <normal strength="1"/>
      <effect type="dirt" amount="0.5929268619278446" scale="0.0803573248357598" contrast="0.49585330984555187" seed="522360291" color-variation="0.2" space="object" extent-min="0" extent-max="0.553358593559824" color="0.1 0.075 0.05" angle="0"/>
    </slot>
    <slot name="tires" material="rubber_black" rule="car.material.*" u="0.3419238973874599" candidate="0">
      <base_color value="0.025 0.025 0.025"/>
      <metallic value="0"/>
      <roughness value="0.8"/>
      <specular value="0.3"/>
      <ior value="1.45"/>
      <transmission value="0"/>
      <emission color="0 0 0" strength="0"/>
      <alpha value="1"/>
      <normal strength="1"/>
      <effect type="dirt" amount="0.5929268619278446" scale="0.0803573248357598" contrast="0.49585330984555187" seed="522360291" color-variation="0.2" space="object" extent-min="0" extent-max="0.553358593559824" color="0.1 0.075 0.05" angle="0"/>
    </slot>
    <slot name="trim" material="chrome" rule="car.material.*" u="0.025967188412323594" candidate="0">
      <base_color value="0.55 0.56 0.55"/>
      <metallic value="1"/>
      <roughness value="0.05"/>
      <specular value="0.5"/>
      <ior value="1.45"/>
      <transmission value="0"/>
      <emission color="0 0 0" strength="0"/>
      <alpha value="1"/>
      <normal strength="1"/>
      <effect type="dirt" amount="0.5929268619278446" scale="0.0803573248357598" contrast="0.49585330984555187" seed="522360291" color-variation="0.2" space="object" extent-min="0" extent-max="0.553358593559824" color="0.1 0.075 0.05" angle="0"/>
    </slot>
  </object>
  <object name="crate" instance="2" model="crate" class="crate" class_id="9">
    <mesh file="meshes/crate.spm"/>
    <transform>0.8024565163618821 -0.5967105993263003 0 0.9001438437029718 0.5967105993263003 0.8024565163618821 0 -2.496487988391891 0 0 1 -0.45 0 0 0 1</transform>
    <slot name="body" material="oak_planks" rule="crate.material.*" u="0.04127176618203521" candidate="0">
      <base_color value="1 1 1"><texture file="textures/wood_grain_albedo.png" colorspace="srgb" scale="2 2" offset="0 0" rotation="0"/></base_color>
      <metallic value="0"/>
      <roughness value="0.55"/>
      <specular value="0.5"/>
      <ior value="1.45"/>
      <transmission value="0"/>
      <emission color="0 0 0" strength="0"/>
      <alpha value="1"/>
      <normal strength="1"/>
      <effect type="dirt" amount="0.5929268619278446" scale="0.0803573248357598" contrast="0.49585330984555187" seed="2469528042" color-variation="0.2" space="object" extent-min="0" extent-max="0.553358593559824" color="0.1 0.075 0.05" angle="0"/>
    </slot>
  </object>
  <object name="ball" instance="3" model="ball" class="ball" class_id="8">
    <mesh file="meshes/ball.spm"/>
    <transform>3 0 0 -1.5547106858808548 0 3 0 2.122442319523543 0 0 3 -0.42 0 0 0 1</transform>
    <slot name="surface" material="steel_brushed" rule="ball.material.*" u="0.8109618809539825" candidate="3">
      <base_color value="0.56 0.57 0.58"/>
      <metallic value="1"/>
      <roughness value="0.35"/>
      <specular value="0.5"/>
      <ior value="1.45"/>
      <transmission value="0"/>
      <emission color="0 0 0" strength="0"/>
      <alpha value="1"/>
      <normal strength="1"/>
      <effect type="rust" amount="0.22539091473445297" scale="0.08225011923947959" contrast="0.5" seed="3426305038" color-variation="0.2" space="object" extent-min="0" extent-max="1" color="0.28 0.09 0.025" angle="0"/>
    </slot>
  </object>
</scene>
