<?xml version="1.0" encoding="UTF-8"?>
<material id="scr_both" kind="both" tags="plastic" targets="screen">
  <base_color value="0.03 0.03 0.03"/>
</material>
