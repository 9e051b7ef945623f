<?xml version="1.0" encoding="UTF-8"?>
<scenario format="1" name="emission">
  <sampling samples="1" seed="0" sequence="sobol"/>
  <image width="96" height="72" spp="1" max_bounces="8"/>
  <object name="floor">
    <model ids="table_top"/>
    <material slot="top" ids="pine"/>
    <scale><fixed value="2.5"/></scale>
    <z><fixed value="-0.0625"/></z>
  </object>
  <object name="tv">
    <model ids="tv_screen_panel"/>
    <material slot="screen" ids="tv_screen_test_pattern"/>
    <z><fixed value="0.6"/></z>
    <pitch><fixed value="70"/></pitch>
  </object>
  <object name="ball">
    <model ids="ball"/>
    <material slot="surface" ids="plastic_white"/>
    <x><fixed value="0.6"/></x>
    <y><fixed value="0.45"/></y>
    <z><fixed value="0.275"/></z>
    <scale><fixed value="2.5"/></scale>
  </object>
  <camera>
    <azimuth><fixed value="10"/></azimuth>
    <elevation><fixed value="22"/></elevation>
    <distance><fixed value="3"/></distance>
    <target_z><fixed value="0.25"/></target_z>
    <fov><fixed value="50"/></fov>
  </camera>
</scenario>
