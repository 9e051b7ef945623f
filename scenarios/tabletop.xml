<?xml version="1.0" encoding="UTF-8"?>
<!-- A table top (issue 11): a cup, a book and a ball standing on a table
     (its top at z = 0.77 m), each in its own part of the top, with a chair
     and a crate beside the table as distractors, on a floor drawn from the
     materials tagged "floor" (the tag rule), under the indoor HDRIs and a
     ceiling lamp.  Every model rests on its support: z is the
     support's height plus half the model's height (models are centred on
     their origin).  The distractors are annotated like the rest: marking
     them annotated="false" and placing objects on the table's declared
     support surface is issue 11's placement work. -->
<scenario format="1" name="tabletop"
          description="Objects on a table, with distractors beside it">
  <sampling samples="32" seed="9" sequence="sobol-owen"/>
  <order by="environment"/>
  <image width="320" height="240" spp="16" max_bounces="4"/>

  <object name="table">
    <model ids="table"/>
    <z><fixed value="0.385"/></z>
    <yaw><uniform min="-10" max="10"/></yaw>
    <material slot="*"/>
  </object>

  <object name="cup">
    <model classes="cup"/>
    <x><uniform min="-0.45" max="-0.2"/></x>
    <y><uniform min="-0.25" max="0.1"/></y>
    <z><fixed value="0.82"/></z>
    <yaw><uniform min="0" max="360"/></yaw>
    <material slot="*"/>
  </object>

  <object name="book">
    <model classes="book"/>
    <x><uniform min="-0.05" max="0.15"/></x>
    <y><uniform min="-0.12" max="0.12"/></y>
    <z><fixed value="0.788"/></z>
    <yaw><uniform min="0" max="360"/></yaw>
    <material slot="*"/>
  </object>

  <object name="ball">
    <model classes="ball"/>
    <x><uniform min="0.3" max="0.45"/></x>
    <y><uniform min="-0.2" max="0.2"/></y>
    <z><fixed value="0.88"/></z>
    <material slot="*"/>
  </object>

  <object name="chair">
    <model ids="chair_cafe"/>
    <x><uniform min="-0.4" max="0.4"/></x>
    <y><uniform min="0.75" max="0.95"/></y>
    <z><fixed value="0.42"/></z>
    <yaw><normal mean="-90" stddev="15"/></yaw>
    <material slot="*"/>
  </object>

  <object name="crate">
    <model ids="crate"/>
    <x><uniform min="1.1" max="1.5"/></x>
    <y><uniform min="-0.8" max="0.2"/></y>
    <z><fixed value="0.3"/></z>
    <yaw><uniform min="0" max="360"/></yaw>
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

  <camera>
    <azimuth><uniform min="-60" max="60"/></azimuth>
    <elevation><uniform min="20" max="50"/></elevation>
    <distance><uniform min="1.8" max="2.5"/></distance>
    <target_z><fixed value="0.8"/></target_z>
    <fov><fixed value="45"/></fov>
  </camera>
</scenario>
