<?xml version="1.0" encoding="UTF-8"?>
<!-- sampler_db: m_train is in pool train only. -->
<scenario format="1" name="empty-pool-model">
  <sampling samples="4"/>
  <object name="obj">
    <model ids="m_train"/>
    <material slot="*"/>
  </object>
  <split name="train" samples="4" pool="train"/>
  <split name="val" samples="4" pool="val"/>
</scenario>
