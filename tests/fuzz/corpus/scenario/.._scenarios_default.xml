<?xml version="1.0" encoding="UTF-8"?>
<!-- The bundled default: everyday objects of the default database, each slot
     filled with a compatible material (universal by tag, targeted by
     target), under the bundled HDR environment maps, seen from an orbiting
     camera.  Grouped by environment, then model, for resource reuse. -->
<scenario format="1" name="default"
          description="Objects of the default database under HDR environments">
  <sampling samples="64" seed="1" sequence="sobol-owen"/>
  <order by="environment object.model"/>
  <image width="320" height="240" spp="32"/>

  <object name="object">
    <model classes="crate ball cup book tv road_sign tire table chair"/>
    <yaw><uniform min="0" max="360"/></yaw>
    <material slot="*"/>
  </object>

  <environment>
    <rotation><uniform min="0" max="360"/></rotation>
    <intensity><loguniform min="0.5" max="2"/></intensity>
  </environment>

  <camera>
    <azimuth><uniform min="0" max="360"/></azimuth>
    <elevation><normal mean="20" stddev="10" min="2" max="60"/></elevation>
    <distance><uniform min="2.5" max="4"/></distance>
    <target_z><fixed value="0.2"/></target_z>
    <fov><fixed value="40"/></fov>
  </camera>
</scenario>
