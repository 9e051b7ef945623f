<?xml version="1.0" encoding="UTF-8"?>
<scene format="1" scenario="effects-ablation" database="synthpipe default" index="0">
  <sample sequence="sobol-owen" seed="53" point="0" dimensions="35">0.5361178840976208 0.46433933288790286 0.5937904810998589 0.17425491707399487 0.9946581274271011 0.08964053331874311 0.6979237794876099 0.28488651220686734 0.9666585377417505 0.8730805192608386 0.19792180112563074 0.9704296092968434 0.748699068557471 0.34690892277285457 0.553419885924086 0.5464686565101147 0.661890909075737 0.12670064601115882 0.9057229815516621 0.771492020227015 0.6773020944092423 0.40219878661446273 0.11621330818161368 0.7116084657609463 0.0875461979303509 0.868315793806687 0.6140960396733135 0.7628365587443113 0.8516167812049389 0.8134764446876943 0.3343270914629102 0.2907355565112084 0.8929763147607446 0.22266765544191003 0.31991490814834833</sample>
  <parameters>
    <param name="car.model" coord="0" u="0.5361178840976208" value="car" candidate="0"/>
    <param name="car.yaw" coord="1" u="0.46433933288790286" value="-1.4264266844838858"/>
    <param name="car.material.paint" coord="2" u="0.5937904810998589"/>
    <param name="car.material.*" coord="3" u="0.17425491707399487"/>
    <param name="crate.model" coord="4" u="0.9946581274271011" value="crate" candidate="0"/>
    <param name="crate.x" coord="5" u="0.08964053331874311" value="0.48964053331874313"/>
    <param name="crate.y" coord="6" u="0.6979237794876099" value="-2.181245732307434"/>
    <param name="crate.z" coord="7" u="0.28488651220686734" value="-0.45"/>
    <param name="crate.yaw" coord="8" u="0.9666585377417505" value="86.99926839675754"/>
    <param name="crate.material.*" coord="9" u="0.8730805192608386"/>
    <param name="ball.model" coord="10" u="0.19792180112563074" value="ball" candidate="0"/>
    <param name="ball.x" coord="11" u="0.9704296092968434" value="-0.6295703907031567"/>
    <param name="ball.y" coord="12" u="0.748699068557471" value="2.3743495342787355"/>
    <param name="ball.z" coord="13" u="0.34690892277285457" value="-0.42"/>
    <param name="ball.scale" coord="14" u="0.553419885924086" value="3"/>
    <param name="ball.material.*" coord="15" u="0.5464686565101147"/>
    <param name="environment" coord="16" u="0.661890909075737" value="night" candidate="3"/>
    <param name="environment.rotation" coord="17" u="0.12670064601115882" value="45.61223256401718"/>
    <param name="camera.azimuth" coord="18" u="0.9057229815516621" value="48.68675778619945"/>
    <param name="camera.elevation" coord="19" u="0.771492020227015" value="28.14476060681045"/>
    <param name="camera.distance" coord="20" u="0.6773020944092423" value="8.354604188818485"/>
    <param name="camera.target_z" coord="21" u="0.40219878661446273" value="-0.3"/>
    <param name="camera.fov" coord="22" u="0.11621330818161368" value="50"/>
    <param name="effect.dirt.on" coord="23" u="0.7116084657609463" value="1"/>
    <param name="effect.dirt.amount" coord="24" u="0.0875461979303509" value="0.16128233855124563"/>
    <param name="effect.dirt.scale" coord="25" u="0.868315793806687" value="0.3041846560952455"/>
    <param name="effect.dirt.contrast" coord="26" u="0.6140960396733135" value="0.6684576238039881"/>
    <param name="effect.dirt.seed" coord="27" u="0.7628365587443113" value="76283.65587443113"/>
    <param name="effect.dirt.extent-max" coord="28" u="0.8516167812049389" value="0.8961317468434571"/>
    <param name="effect.rust.amount" coord="29" u="0.8134764446876943" value="0.7694335112813859"/>
    <param name="effect.rust.scale" coord="30" u="0.3343270914629102" value="0.03425426113629741"/>
    <param name="effect.scratches.amount" coord="31" u="0.2907355565112084" value="0.17444133390672503"/>
    <param name="effect.scratches.angle" coord="32" u="0.8929763147607446" value="160.73573665693402"/>
    <param name="effect.icing.on" coord="33" u="0.22266765544191003" value="1"/>
    <param name="effect.icing.amount" coord="34" u="0.31991490814834833" value="0.3599574540741741"/>
  </parameters>
  <image width="320" height="240" spp="32" max_bounces="8"/>
  <camera projection="perspective" fov="50">
    <position>4.863342545966631 5.5332469558197275 3.6408740855711037</position>
    <target>0 0 -0.3</target>
    <up>-0.3114052568640771 -0.354299984688193 0.8817586329871481</up>
    <matrix>-0.7511115737018884 -0.3114052568640771 0.5821152547807785 4.863342545966631 0.6601752826720132 -0.354299984688193 0.6622991144482028 5.5332469558197275 0 0.8817586329871481 0.47170087253749665 3.6408740855711037 0 0 0 1</matrix>
  </camera>
  <environment id="night" file="hdri/night.exr" rotation="45.61223256401718" intensity="1"/>
  <object name="car" instance="1" model="car" class="car" class_id="6">
    <mesh file="meshes/car.spm"/>
    <transform>0.9996901145271678 0.024893270509476925 0 0 -0.024893270509476925 0.9996901145271678 0 0 0 0 1 0 0 0 0 1</transform>
    <slot name="paint" material="car_paint_red" rule="car.material.paint" u="0.5937904810998589" candidate="1">
      <base_color value="0.45 0.01 0.01"/>
      <metallic value="0"/>
      <roughness value="0.12"/>
      <specular value="0.8"/>
      <ior value="1.45"/>
      <transmission value="0"/>
      <emission color="0 0 0" strength="0"/>
      <alpha value="1"/>
      <normal strength="1"/>
      <effect type="dirt" amount="0.16128233855124563" scale="0.3041846560952455" contrast="0.6684576238039881" seed="1470064981" color-variation="0.2" space="object" extent-min="0" extent-max="0.8961317468434571" color="0.1 0.075 0.05" angle="0"/>
      <effect type="scratches" amount="0.17444133390672503" scale="0.05" contrast="0.5" seed="4012945436" color-variation="0.2" space="object" extent-min="0" extent-max="1" color="0.6 0.6 0.6" angle="160.73573665693402"/>
      <effect type="icing" amount="0.3599574540741741" scale="0.2" contrast="0.5" seed="2614859867" color-variation="0.2" space="world" extent-min="0" extent-max="1" color="0.8 0.85 0.9" angle="0"/>
    </slot>
    <slot name="windows" material="glass_clear" rule="car.material.*" u="0.19655968132428825" candidate="0">
      <base_color value="1 1 1"/>
      <metallic value="0"/>
      <roughness value="0"/>
      <specular value="0.5"/>
      <ior value="1.5"/>
      <transmission value="1"/>
      <emission color="0 0 0" strength="0"/>
      <alpha value="1"/>
      <normal strength="1"/>
      <effect type="dirt" amount="0.16128233855124563" scale="0.3041846560952455" contrast="0.6684576238039881" seed="1470064981" color-variation="0.2" space="object" extent-min="0" extent-max="0.8961317468434571" color="0.1 0.075 0.05" angle="0"/>
      <effect type="icing" amount="0.3599574540741741" scale="0.2" contrast="0.5" seed="2614859867" color-variation="0.2" space="world" extent-min="0" extent-max="1" color="0.8 0.85 0.9" angle="0"/>
    </slot>
    <slot name="tires" material="tire_worn" rule="car.material.*" u="0.8636165752541274" candidate="1">
      <base_color value="0.04 0.04 0.04"/>
      <metallic value="0"/>
      <roughness value="0.9"/>
      <specular value="0.25"/>
      <ior value="1.45"/>
      <transmission value="0"/>
      <emission color="0 0 0" strength="0"/>
      <alpha value="1"/>
      <normal strength="1"/>
      <effect type="dirt" amount="0.16128233855124563" scale="0.3041846560952455" contrast="0.6684576238039881" seed="1470064981" color-variation="0.2" space="object" extent-min="0" extent-max="0.8961317468434571" color="0.1 0.075 0.05" angle="0"/>
    </slot>
    <slot name="trim" material="plastic_matte_black" rule="car.material.*" u="0.5476598662789911" candidate="2">
      <base_color value="0.02 0.02 0.02"/>
      <metallic value="0"/>
      <roughness value="0.75"/>
      <specular value="0.5"/>
      <ior value="1.46"/>
      <transmission value="0"/>
      <emission color="0 0 0" strength="0"/>
      <alpha value="1"/>
      <normal strength="1"/>
      <effect type="dirt" amount="0.16128233855124563" scale="0.3041846560952455" contrast="0.6684576238039881" seed="1470064981" color-variation="0.2" space="object" extent-min="0" extent-max="0.8961317468434571" color="0.1 0.075 0.05" angle="0"/>
      <effect type="icing" amount="0.3599574540741741" scale="0.2" contrast="0.5" seed="2614859867" color-variation="0.2" space="world" extent-min="0" extent-max="1" color="0.8 0.85 0.9" angle="0"/>
    </slot>
  </object>
  <object name="crate" instance="2" model="crate" class="crate" class_id="9">
    <mesh file="meshes/crate.spm"/>
    <transform>0.052348707624762444 -0.9986288664013359 0 0.48964053331874313 0.9986288664013359 0.052348707624762444 0 -2.181245732307434 0 0 1 -0.45 0 0 0 1</transform>
    <slot name="body" material="walnut" rule="crate.material.*" u="0.6824120250530541" candidate="2">
      <base_color value="0.16 0.09 0.05"/>
      <metallic value="0"/>
      <roughness value="0.45"/>
      <specular value="0.5"/>
      <ior value="1.45"/>
      <transmission value="0"/>
      <emission color="0 0 0" strength="0"/>
      <alpha value="1"/>
      <normal strength="1"/>
      <effect type="dirt" amount="0.16128233855124563" scale="0.3041846560952455" contrast="0.6684576238039881" seed="910545104" color-variation="0.2" space="object" extent-min="0" extent-max="0.8961317468434571" color="0.1 0.075 0.05" angle="0"/>
    </slot>
  </object>
  <object name="ball" instance="3" model="ball" class="ball" class_id="8">
    <mesh file="meshes/ball.spm"/>
    <transform>3 0 0 -0.6295703907031567 0 3 0 2.3743495342787355 0 0 3 -0.42 0 0 0 1</transform>
    <slot name="surface" material="aluminium" rule="ball.material.*" u="0.2494501972105354" candidate="0">
      <base_color value="0.91 0.92 0.92"/>
      <metallic value="1"/>
      <roughness value="0.25"/>
      <specular value="0.5"/>
      <ior value="1.45"/>
      <transmission value="0"/>
      <emission color="0 0 0" strength="0"/>
      <alpha value="1"/>
      <normal strength="1"/>
      <effect type="rust" amount="0.7694335112813859" scale="0.03425426113629741" contrast="0.5" seed="2996452304" color-variation="0.2" space="object" extent-min="0" extent-max="1" color="0.28 0.09 0.025" angle="0"/>
    </slot>
  </object>
</scene>
