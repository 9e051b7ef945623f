<?xml version="1.0" encoding="UTF-8"?>
<scenario format="1" name="rule-unknown-slot">
  <sampling samples="4"/>
  <object name="car">
    <model classes="car"/>
    <material slot="paint" tags="car_paint"/>
    <material slot="wheel"/>
    <material slot="*"/>
  </object>
</scenario>
