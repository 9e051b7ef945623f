<?xml version="1.0" encoding="UTF-8"?>
<material id="metal_val" kind="universal" tags="metal" pool="val">
  <base_color value="0.8 0.8 0.8"/>
</material>
