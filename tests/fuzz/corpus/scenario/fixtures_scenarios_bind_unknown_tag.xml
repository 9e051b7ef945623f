<?xml version="1.0" encoding="UTF-8"?>
<scenario format="1" name="unknown-tag">
  <sampling samples="4"/>
  <object name="obj">
    <model classes="crate"/>
    <material slot="*"/>
  </object>
  <object name="ship">
    <model tags="spaceship"/>
    <material slot="*"/>
  </object>
</scenario>
