<?xml version="1.0" encoding="UTF-8"?>
<!-- The bundled default: three to five everyday objects of the default
     database (crates, balls, tires, chairs, TVs: each instance its own
     model) placed on a ground without overlapping and resting on it by
     their lowest point, under the bundled HDR environment maps and a sun,
     so that they cast shadows.  The ground's material is drawn by the tag
     rule from the materials tagged "ground" (asphalt, floor tiles, grass);
     every slot of every object is filled with a compatible material.  The
     camera orbits the group and is resampled until every object is inside
     the frame.  Grouped by environment map, for resource reuse. -->
<scenario format="1" name="default"
          description="Objects of the default database on a ground, with shadows, under HDR environments">
  <sampling samples="64" seed="1" sequence="sobol-owen"/>
  <order by="environment"/>
  <image width="320" height="240" spp="16" max_bounces="4"/>

  <object name="object" max="5">
    <model ids="crate ball tire chair_wood chair_cafe tv"/>
    <count><choice values="3 4 5"/></count>
    <yaw><uniform min="0" max="360"/></yaw>
    <place spacing="0.25"><disk radius="1.6"/></place>
    <material slot="*"/>
  </object>

  <environment>
    <rotation><uniform min="0" max="360"/></rotation>
    <intensity><loguniform min="0.5" max="2"/></intensity>
  </environment>

  <ground mode="surface" size="40">
    <material tags="ground"/>
  </ground>

  <light name="sun" type="sun">
    <azimuth><uniform min="0" max="360"/></azimuth>
    <elevation><uniform min="25" max="65"/></elevation>
    <strength><uniform min="1.5" max="4"/></strength>
  </light>

  <camera aim="group">
    <azimuth><uniform min="0" max="360"/></azimuth>
    <elevation><normal mean="25" stddev="8" min="10" max="50"/></elevation>
    <distance><uniform min="4.5" max="6"/></distance>
    <target_z><fixed value="0"/></target_z>
    <fov><fixed value="45"/></fov>
    <framing inside="true" attempts="8"/>
  </camera>
</scenario>
