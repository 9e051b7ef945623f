<?xml version="1.0" encoding="UTF-8"?>
<scenario format="1" name="palette-mode">
  <sampling samples="4"/>
  <object name="car">
    <model classes="car"/>
    <material slot="paint" tags="car_paint">
      <palette><color rgb="0.1 0.1 0.1"/><color rgb="0.5 0.5 0.5"/></palette>
    </material>
    <material slot="*"/>
  </object>
  <variant name="plain">
    <override param="car.material.paint" ids="car_paint_red"/>
  </variant>
</scenario>
