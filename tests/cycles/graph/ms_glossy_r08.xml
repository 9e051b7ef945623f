<?xml version="1.0" encoding="UTF-8"?>
<!-- Cycles agreement of Multiscatter GGX (docs/cycles-agreement.md): a ball
     of ms_glossy_r08 on a checker floor under the gradient sky HDRI of
     tests/fixtures/graph_db (no sun: a rough glass would focus it into a
     caustic whose noise swamps the comparison), 48 x 36. -->
<scenario format="1" name="cycles-graph-ms_glossy_r08"
          description="Cycles agreement: Multiscatter GGX, ms_glossy_r08">
  <sampling samples="1" seed="0" sequence="sobol"/>
  <image width="48" height="36" spp="1" max_bounces="8"/>
  <object name="floor"><model ids="floor"/></object>
  <object name="ball">
    <model ids="ball"/>
    <material slot="surface" ids="ms_glossy_r08"/>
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
