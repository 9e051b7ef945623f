<?xml version="1.0" encoding="UTF-8"?>
<!-- Cycles agreement for a shader-graph material (docs/format-graph.md):
     a ball of wax_subsurface on a checker floor (graph materials of
     tests/fixtures/graph_db) under a gradient sky and a sun. -->
<scenario format="1" name="cycles-graph-wax_subsurface"
          description="Cycles agreement: graph material wax_subsurface">
  <sampling samples="1" seed="0" sequence="sobol"/>
  <image width="96" height="72" spp="1" max_bounces="8"/>
  <object name="floor"><model ids="floor"/></object>
  <object name="ball">
    <model ids="ball"/>
    <material slot="surface" ids="wax_subsurface"/>
    <z><fixed value="0.4"/></z>
  </object>
  <environment ids="sky"><rotation><fixed value="0"/></rotation></environment>
  <light name="sun" type="sun" color="1 0.97 0.92">
    <azimuth><fixed value="120"/></azimuth>
    <elevation><fixed value="40"/></elevation>
    <strength><fixed value="2"/></strength>
    <angle><fixed value="0.53"/></angle>
  </light>
  <camera>
    <azimuth><fixed value="20"/></azimuth>
    <elevation><fixed value="25"/></elevation>
    <distance><fixed value="2.5"/></distance>
    <target_z><fixed value="0.3"/></target_z>
    <fov><fixed value="40"/></fov>
  </camera>
</scenario>
