<?xml version="1.0" encoding="UTF-8"?>
<scenario format="1" name="order-material">
  <sampling samples="4"/>
  <order by="car.model car.material.paint"/>
  <object name="car">
    <model classes="car"/>
    <material slot="paint" tags="car_paint"/>
    <material slot="*"/>
  </object>
</scenario>
