<?xml version="1.0" encoding="UTF-8"?>
<!-- Cycles agreement of the GGX glass eval (docs/cycles-agreement.md,
     "Multiscatter GGX"): the ball of ms_glass_r06 with distribution GGX, on a
     checker floor under the gradient sky HDRI of tests/fixtures/graph_db, 48 x 36.
     Cycles' transmission eval has no half-vector side test; with one, this
     renderer was 1.15 % darker at 2048 spp. -->
<scenario format="1" name="cycles-graph-ggx_glass_r06"
          description="Cycles agreement: GGX glass, ggx_glass_r06">
  <sampling samples="1" seed="0" sequence="sobol"/>
  <image width="48" height="36" spp="1" max_bounces="8"/>
  <object name="floor"><model ids="floor"/></object>
  <object name="ball">
    <model ids="ball"/>
    <material slot="surface" ids="ggx_glass_r06"/>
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
