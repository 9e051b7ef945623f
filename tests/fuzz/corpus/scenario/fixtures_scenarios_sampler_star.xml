<?xml version="1.0" encoding="UTF-8"?>
<!-- sampler_db: duo has the dummy slots left, right (plastic) and trim
     (metal) and the fixed slot bolt.  left and right are filled by the
     catch-all from one coordinate; trim has its own rule. -->
<scenario format="1" name="star">
  <sampling samples="512" seed="2" sequence="sobol"/>
  <object name="d">
    <model ids="duo"/>
    <material slot="*"/>
    <material slot="trim"/>
  </object>
</scenario>
