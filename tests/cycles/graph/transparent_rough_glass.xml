<?xml version="1.0" encoding="UTF-8"?>
<!-- Cycles agreement of a Transparent closure mixed with a rough Refraction
     (docs/cycles-agreement.md, "A Transparent sample in a mixture"): a ball of
     transparent_rough_glass on a checker floor under the gradient sky HDRI of
     tests/fixtures/graph_db, 48 x 36. -->
<scenario format="1" name="cycles-graph-transparent_rough_glass"
          description="Cycles agreement: a Transparent sample in a mixture, transparent_rough_glass">
  <sampling samples="1" seed="0" sequence="sobol"/>
  <image width="48" height="36" spp="1" max_bounces="8"/>
  <object name="floor"><model ids="floor"/></object>
  <object name="ball">
    <model ids="ball"/>
    <material slot="surface" ids="transparent_rough_glass"/>
    <z><fixed value="0.4"/></z>
  </object>
  <environment ids="sky"><rotation><fixed value="0"/></rotation></environment>
  <camera>
    <azimuth><fixed value="20"/></azimuth>
    <elevation><fixed value="25"/></elevation>
    <distance><fixed value="2.0"/></distance>
    <target_z><fixed value="0.35"/></target_z>
    <fov><fixed value="40"/></fov>
  </camera>
</scenario>
