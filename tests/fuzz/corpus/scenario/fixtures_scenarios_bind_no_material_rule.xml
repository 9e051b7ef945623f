<?xml version="1.0" encoding="UTF-8"?>
<scenario format="1" name="no-material-rule">
  <sampling samples="4"/>
  <object name="thing">
    <model classes="crate"/>
    <material slot="body"/>
  </object>
  <object name="ball">
    <model classes="ball"/>
  </object>
</scenario>
