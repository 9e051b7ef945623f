<?xml version="1.0" encoding="UTF-8"?>
<!-- Cycles agreement of anisotropic Beckmann (docs/cycles-agreement.md): a ball
     of beckmann_aniso on a checker floor under the gradient sky HDRI of
     tests/fixtures/graph_db, 48 x 36: the floor's reflection in the ball is
     found by BSDF sampling alone, where Cycles 3.4 samples the anisotropic
     Beckmann lobe as an isotropic one (docs/bsdf.md). -->
<scenario format="1" name="cycles-graph-beckmann_aniso"
          description="Cycles agreement: anisotropic Beckmann, beckmann_aniso">
  <sampling samples="1" seed="0" sequence="sobol"/>
  <image width="48" height="36" spp="1" max_bounces="8"/>
  <object name="floor"><model ids="floor"/></object>
  <object name="ball">
    <model ids="ball"/>
    <material slot="surface" ids="beckmann_aniso"/>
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
