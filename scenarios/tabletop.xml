<?xml version="1.0" encoding="UTF-8"?>
<!-- A table top (issue 11): two to four cups, books and balls placed on the
     top of a table (its support surface "top", materials_db/models/table.xml)
     without overlaps, and one to three chairs and crates around the table
     as distractors (annotated="false": in the picture, not in the labels),
     on a floor drawn from the materials tagged "floor", under the indoor
     HDRIs and a ceiling lamp.  The camera aims at the objects on the table,
     resampled until each is in the frame and at least 30 % visible. -->
<scenario format="1" name="tabletop"
          description="Objects on a table, with distractors beside it">
  <sampling samples="32" seed="9" sequence="sobol-owen"/>
  <order by="environment"/>
  <image width="320" height="240" spp="16" max_bounces="4"/>

  <object name="table">
    <model ids="table"/>
    <yaw><uniform min="0" max="360"/></yaw>
    <place><disk radius="0.2"/></place>
    <material slot="*"/>
  </object>

  <object name="item" max="4">
    <model classes="cup book ball"/>
    <count><choice values="2 3 4"/></count>
    <yaw><uniform min="0" max="360"/></yaw>
    <place spacing="0.03"><on object="table"/></place>
    <material slot="*"/>
  </object>

  <object name="clutter" max="3" annotated="false">
    <model ids="crate chair_wood chair_cafe"/>
    <count><choice values="1 2 3"/></count>
    <yaw><uniform min="0" max="360"/></yaw>
    <place spacing="0.1"><disk radius="2.2" inner="1.0"/></place>
    <material slot="*"/>
  </object>

  <environment tags="indoor">
    <rotation><uniform min="0" max="360"/></rotation>
  </environment>

  <ground mode="surface" size="30">
    <material tags="floor"/>
  </ground>

  <light name="lamp" type="area">
    <x><uniform min="-1" max="1"/></x>
    <y><uniform min="-1" max="1"/></y>
    <z><fixed value="2.6"/></z>
    <power><uniform min="150" max="400"/></power>
    <size><fixed value="0.6"/></size>
  </light>

  <camera aim="group">
    <azimuth><uniform min="0" max="360"/></azimuth>
    <elevation><uniform min="25" max="55"/></elevation>
    <distance><uniform min="1.8" max="2.6"/></distance>
    <target_z><fixed value="0"/></target_z>
    <fov><fixed value="45"/></fov>
    <framing inside="true" visible="0.3" attempts="12"/>
  </camera>
</scenario>
