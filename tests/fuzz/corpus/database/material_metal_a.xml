<?xml version="1.0" encoding="UTF-8"?>
<material id="metal_a" kind="universal" tags="metal">
  <base_color value="0.9 0.9 0.9"/>
</material>
