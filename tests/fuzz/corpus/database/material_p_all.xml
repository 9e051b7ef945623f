<?xml version="1.0" encoding="UTF-8"?>
<material id="p_all" kind="universal" tags="plastic">
  <base_color value="0.4 0.4 0.4"/>
</material>
