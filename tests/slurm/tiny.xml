<?xml version="1.0" encoding="UTF-8"?>
<!-- The scenario of the Slurm array test (tests/slurm/array.sh): the bundled
     default made tiny (48 x 36 pixels, 2 samples per pixel) with two splits
     and one variant, so the frames of four shards come from several groups
     and the shard boundaries fall inside groups: (5 + 3) samples x (base +
     1 variant) = 16 frames. -->
<scenario format="1" name="slurm-tiny"
          description="Objects of the default database, tiny, for the Slurm test">
  <sampling samples="8" seed="7" sequence="sobol-owen"/>
  <order by="environment object.model"/>
  <image width="48" height="36" spp="2"/>

  <object name="object">
    <model classes="crate ball cup book"/>
    <yaw><uniform min="0" max="360"/></yaw>
    <material slot="*"/>
  </object>

  <environment>
    <rotation><uniform min="0" max="360"/></rotation>
    <intensity><loguniform min="0.5" max="2"/></intensity>
  </environment>

  <camera>
    <azimuth><uniform min="0" max="360"/></azimuth>
    <elevation><uniform min="10" max="40"/></elevation>
    <distance><uniform min="2.5" max="4"/></distance>
    <target_z><fixed value="0.2"/></target_z>
    <fov><fixed value="40"/></fov>
  </camera>

  <split name="train" samples="5"/>
  <split name="val" samples="3"/>
  <variant name="dim" description="the same samples under a dimmer environment">
    <set param="environment.intensity" value="0.3"/>
  </variant>
</scenario>
