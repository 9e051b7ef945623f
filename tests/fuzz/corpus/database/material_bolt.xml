<?xml version="1.0" encoding="UTF-8"?>
<material id="bolt" kind="fixed" pool="val">
  <base_color value="0.6 0.6 0.6"/>
</material>
