<?xml version="1.0" encoding="UTF-8"?>
<model id="m_test" class="thing" pool="test">
  <primitive shape="cube" size="1"/>
  <slot name="body" tags="plastic"/>
</model>
