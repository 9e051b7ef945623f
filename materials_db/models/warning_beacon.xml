<?xml version="1.0" encoding="UTF-8"?>
<model id="warning_beacon" name="Warning beacon" class="lamp" tags="outdoor street">
  <mesh file="meshes/warning_beacon.spm"/>
  <slot name="orange_beacon_light" material="beacon_light_orange"/>
</model>
