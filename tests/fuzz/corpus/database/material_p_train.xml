<?xml version="1.0" encoding="UTF-8"?>
<material id="p_train" kind="universal" tags="plastic" pool="train">
  <base_color value="0.1 0.1 0.1"/>
</material>
