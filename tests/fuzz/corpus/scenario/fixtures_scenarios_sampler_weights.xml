<?xml version="1.0" encoding="UTF-8"?>
<!-- Weighted selections.  Models: ball 3 (id), cup 2 (class beats tag),
     crate 1 (default).  Car paint: red has weight 0.  Environments: day 3,
     night 1, sunset 0 (the last candidate).  Palette: zero weights in the
     middle and at the end. -->
<scenario format="1" name="weights">
  <sampling samples="30000" seed="4" sequence="sobol-owen"/>
  <object name="obj">
    <model classes="ball crate cup">
      <weight id="ball" value="3"/>
      <weight tag="kitchen" value="5"/>
      <weight class="cup" value="2"/>
    </model>
    <material slot="*"/>
  </object>
  <object name="car">
    <model classes="car"/>
    <material slot="paint" tags="car_paint">
      <weight id="car_paint_red" value="0"/>
      <palette>
        <color name="black" rgb="0.01 0.01 0.01" weight="3"/>
        <color name="green" rgb="0 0.5 0" weight="0"/>
        <color name="grey" rgb="0.18 0.18 0.19" weight="3"/>
        <color name="red" rgb="0.45 0.02 0.02" weight="1"/>
        <color name="white" rgb="0.8 0.8 0.8" weight="2"/>
        <color name="pink" rgb="0.9 0.5 0.5" weight="0"/>
      </palette>
    </material>
    <material slot="*"/>
  </object>
  <environment tags="outdoor">
    <weight tag="day" value="3"/>
    <weight id="sunset" value="0"/>
  </environment>
</scenario>
