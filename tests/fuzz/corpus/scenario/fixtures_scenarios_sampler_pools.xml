<?xml version="1.0" encoding="UTF-8"?>
<!-- sampler_db: items restricted to pools; splits with default and explicit
     offsets. -->
<scenario format="1" name="pools">
  <sampling samples="64" seed="21" sequence="sobol-owen"/>
  <object name="obj">
    <model classes="thing"/>
    <material slot="*"/>
  </object>
  <object name="gadget">
    <model ids="duo tv"/>
    <material slot="*"/>
  </object>
  <environment/>
  <camera>
    <azimuth><uniform min="0" max="360"/></azimuth>
  </camera>
  <split name="train" samples="96" pool="train"/>
  <split name="val" samples="32" pool="val" seed="5"/>
  <split name="test" samples="32" pool="test" offset="4096"/>
  <split name="trainval" samples="16" pool="train val"/>
</scenario>
