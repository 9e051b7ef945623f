<?xml version="1.0" encoding="UTF-8"?>
<!-- Cycles agreement of roughness inputs outside [0, 1] (docs/format-graph.md): a
     ball of rough_out_of_range (a Glossy of roughness -0.25 ... -0.35 and an Anisotropic of
     roughness 1.2, both from Math nodes) on a checker floor under the gradient sky HDRI
     of tests/fixtures/graph_db, 48 x 36.  With the roughness clamped to [0, 1] first,
     the Glossy half was a sharp mirror. -->
<scenario format="1" name="cycles-graph-rough_out_of_range"
          description="Cycles agreement: roughness inputs out of range, rough_out_of_range">
  <sampling samples="1" seed="0" sequence="sobol"/>
  <image width="48" height="36" spp="1" max_bounces="8"/>
  <object name="floor"><model ids="floor"/></object>
  <object name="ball">
    <model ids="ball"/>
    <material slot="surface" ids="rough_out_of_range"/>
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
