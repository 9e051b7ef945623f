<?xml version="1.0" encoding="UTF-8"?>
<scenario format="1" name="area_light">
  <sampling samples="1" seed="0" sequence="sobol"/>
  <image width="96" height="72" spp="1" max_bounces="8"/>
  <object name="floor">
    <model ids="table_top"/>
    <material slot="top" ids="pine"/>
    <scale><fixed value="2.5"/></scale>
    <z><fixed value="-0.0625"/></z>
  </object>
  <object name="crate">
    <model ids="crate"/>
    <material slot="body" ids="pine"/>
    <x><fixed value="-0.1"/></x>
    <y><fixed value="-0.4"/></y>
    <z><fixed value="0.3"/></z>
    <yaw><fixed value="25"/></yaw>
  </object>
  <object name="ball">
    <model ids="ball"/>
    <material slot="surface" ids="plastic_white"/>
    <x><fixed value="0.1"/></x>
    <y><fixed value="0.45"/></y>
    <z><fixed value="0.275"/></z>
    <scale><fixed value="2.5"/></scale>
  </object>
  <light name="panel" type="area">
    <x><fixed value="1.5"/></x><y><fixed value="-1.5"/></y><z><fixed value="1.5"/></z>
    <power><fixed value="200"/></power>
    <size><fixed value="0.5"/></size>
  </light>
  <camera>
    <azimuth><fixed value="10"/></azimuth>
    <elevation><fixed value="22"/></elevation>
    <distance><fixed value="3"/></distance>
    <target_z><fixed value="0.25"/></target_z>
    <intrinsics fx="120" fy="100" cx="40" cy="30"/>
  </camera>
</scenario>
