<?xml version="1.0" encoding="UTF-8"?>
<!-- The bundled default: everyday objects of the default database standing
     on a ground (asphalt, grass or floor tiles, drawn by the tag rule from
     the materials tagged "ground") under the bundled HDR environment maps
     and a sun, so that they cast shadows; every slot filled with a
     compatible material (universal by tag, targeted by target); seen from a
     camera orbiting the group.  Each object keeps to its own cell of the
     floor (x and y jitter within it) and rests on the ground: its z is half
     its model's height (the models are centred on their origin).  Grouped
     by environment map, for resource reuse. -->
<scenario format="1" name="default"
          description="Objects of the default database on a ground, with shadows, under HDR environments">
  <sampling samples="64" seed="1" sequence="sobol-owen"/>
  <order by="environment"/>
  <image width="320" height="240" spp="16" max_bounces="4"/>

  <object name="crate">
    <model ids="crate"/>
    <x><uniform min="-1.1" max="-0.7"/></x>
    <y><uniform min="-0.8" max="-0.4"/></y>
    <z><fixed value="0.3"/></z>
    <yaw><uniform min="0" max="360"/></yaw>
    <material slot="*"/>
  </object>

  <object name="chair">
    <model ids="chair_wood"/>
    <x><uniform min="0.6" max="1"/></x>
    <y><uniform min="0.4" max="0.8"/></y>
    <z><fixed value="0.45"/></z>
    <yaw><uniform min="0" max="360"/></yaw>
    <material slot="*"/>
  </object>

  <object name="tire">
    <model ids="tire"/>
    <x><uniform min="-1" max="-0.6"/></x>
    <y><uniform min="0.5" max="0.9"/></y>
    <z><fixed value="0.11"/></z>
    <yaw><uniform min="0" max="360"/></yaw>
    <material slot="*"/>
  </object>

  <object name="ball">
    <model ids="ball"/>
    <x><uniform min="0.5" max="0.9"/></x>
    <y><uniform min="-0.9" max="-0.5"/></y>
    <z><fixed value="0.11"/></z>
    <material slot="*"/>
  </object>

  <object name="tv">
    <model ids="tv"/>
    <x><uniform min="-0.15" max="0.15"/></x>
    <y><uniform min="-0.15" max="0.15"/></y>
    <z><fixed value="0.45"/></z>
    <yaw><uniform min="0" max="360"/></yaw>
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

  <camera>
    <azimuth><uniform min="0" max="360"/></azimuth>
    <elevation><normal mean="25" stddev="8" min="10" max="50"/></elevation>
    <distance><uniform min="4" max="5.5"/></distance>
    <target_z><fixed value="0.3"/></target_z>
    <fov><fixed value="45"/></fov>
  </camera>
</scenario>
