<?xml version="1.0" encoding="UTF-8"?>
<material id="p_all2" kind="universal" tags="plastic glossy">
  <base_color value="0.5 0.5 0.5"/>
</material>
