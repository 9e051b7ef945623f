<?xml version="1.0" encoding="UTF-8"?>
<material id="tv_screen_test_pattern" name="TV screen (test pattern)" kind="targeted" targets="tv_screen">
  <base_color value="0.02 0.02 0.02"/>
  <metallic value="0"/>
  <roughness value="0.1"/>
  <specular value="0.5"/>
  <ior value="1.45"/>
  <transmission value="0"/>
  <emission strength="2"><texture file="textures/checker.png" colorspace="srgb"/></emission>
  <alpha value="1"/>
  <effects accept=""/>
</material>
