<?xml version="1.0" encoding="UTF-8"?>
<!-- sampler_db: metal_val is in pool val only. -->
<scenario format="1" name="empty-pool-material">
  <sampling samples="4"/>
  <object name="obj">
    <model ids="duo"/>
    <material slot="*"/>
    <material slot="trim" ids="metal_val"/>
  </object>
  <split name="val" samples="4" pool="val"/>
  <split name="train" samples="4" pool="train"/>
</scenario>
