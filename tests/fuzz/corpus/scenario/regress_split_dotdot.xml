<?xml version="1.0" encoding="UTF-8"?>
<scenario format="1" name="t">
  <sampling samples="4294967295"/>
  <object name="o"><model classes="crate ball cup"/><material slot="*"/></object>
  <split name=".." samples="2"/>
  <variant name="."><override param="o.model" classes="cup"/></variant>
</scenario>
