<?xml version="1.0" encoding="UTF-8"?>
<material id="tv_screen_off" name="TV screen (off)" kind="targeted" targets="tv_screen">
  <base_color value="0.01 0.01 0.012"/>
  <metallic value="0"/>
  <roughness value="0.05"/>
  <specular value="0.5"/>
  <ior value="1.45"/>
  <transmission value="0"/>
  <alpha value="1"/>
  <effects accept=""/>
</material>
