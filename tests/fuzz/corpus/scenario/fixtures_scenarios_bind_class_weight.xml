<?xml version="1.0" encoding="UTF-8"?>
<scenario format="1" name="class-weight">
  <sampling samples="4"/>
  <object name="car">
    <model classes="car"/>
    <material slot="paint" tags="car_paint">
      <weight class="car" value="2"/>
    </material>
  </object>
</scenario>
