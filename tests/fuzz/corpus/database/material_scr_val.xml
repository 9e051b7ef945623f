<?xml version="1.0" encoding="UTF-8"?>
<material id="scr_val" kind="targeted" targets="screen" pool="val">
  <base_color value="0.02 0.02 0.02"/>
</material>
