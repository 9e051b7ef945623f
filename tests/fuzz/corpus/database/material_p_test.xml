<?xml version="1.0" encoding="UTF-8"?>
<material id="p_test" kind="universal" tags="plastic" pool="test">
  <base_color value="0.3 0.3 0.3"/>
</material>
