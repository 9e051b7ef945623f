<?xml version="1.0" encoding="UTF-8"?>
<material id="car_paint_red" name="Red car paint" kind="universal" tags="car_paint paint">
  <base_color value="0.45 0.01 0.01"/>
  <metallic value="0"/>
  <roughness value="0.12"/>
  <specular value="0.8"/>
  <ior value="1.45"/>
  <transmission value="0"/>
  <alpha value="1"/>
  <effects accept="dirt scratches icing"/>
</material>
