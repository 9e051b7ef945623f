<?xml version="1.0" encoding="UTF-8"?>
<!-- Cycles agreement of the bounce limit (docs/cycles-agreement.md, "Multiscatter GGX"):
     the GGX glass ball of ggx_glass_r06 with max_bounces 2, so that light through the
     ball (in, out: two scatterings) is the last that counts.  Our max_bounces N allows
     N scatterings, Cycles' N allows N + 1; bench/cycles/scene_to_blender.py gives Cycles
     N - 1.  With Cycles at N the image was 26 % brighter (rel_mad 20.8 %), the ball 3 times
     (512 spp); with N - 1: rel_mad 1.17 % (floor 1.01 %), bias -0.00 %. -->
<scenario format="1" name="cycles-graph-bounces_glass"
          description="Cycles agreement: the bounce limit through a glass ball">
  <sampling samples="1" seed="0" sequence="sobol"/>
  <image width="48" height="36" spp="1" max_bounces="2"/>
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
