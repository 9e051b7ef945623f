<?xml version="1.0" encoding="UTF-8"?>
<model id="tv" class="screen">
  <primitive shape="cube" size="1"/>
  <slot name="panel" target="screen"/>
  <slot name="frame" tags="metal"/>
</model>
