<?xml version="1.0" encoding="UTF-8"?>
<material id="p_val" kind="universal" tags="plastic" pool="val">
  <base_color value="0.2 0.2 0.2"/>
</material>
