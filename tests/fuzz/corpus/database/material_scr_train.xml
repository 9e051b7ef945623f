<?xml version="1.0" encoding="UTF-8"?>
<material id="scr_train" kind="targeted" targets="screen" pool="train">
  <base_color value="0.01 0.01 0.01"/>
</material>
