<?xml version="1.0" encoding="UTF-8"?>
<scenario format="1" name="unknown-id">
  <sampling samples="4"/>
  <object name="obj">
    <model classes="crate"/>
    <material slot="*"/>
  </object>
  <environment ids="studio mars"/>
</scenario>
