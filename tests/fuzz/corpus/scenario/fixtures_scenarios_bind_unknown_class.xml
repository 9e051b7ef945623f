<?xml version="1.0" encoding="UTF-8"?>
<scenario format="1" name="unknown-class">
  <sampling samples="4"/>
  <object name="obj">
    <model classes="crate truck"/>
    <material slot="*"/>
  </object>
</scenario>
