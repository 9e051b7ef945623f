<?xml version="1.0" encoding="UTF-8"?>
<material id="car_paint_white" name="White car paint" kind="universal" tags="car_paint paint">
  <base_color value="0.8 0.8 0.8"/>
  <metallic value="0"/>
  <roughness value="0.1"/>
  <specular value="0.8"/>
  <ior value="1.45"/>
  <transmission value="0"/>
  <alpha value="1"/>
  <effects accept="dirt scratches icing"/>
</material>
