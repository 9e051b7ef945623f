<?xml version="1.0" encoding="UTF-8"?>
<scenario format="1" name="override-model-distribution">
  <sampling samples="4"/>
  <object name="car">
    <model classes="car"/>
    <material slot="*"/>
  </object>
  <split name="train" samples="4">
    <override param="car.model"><uniform min="0" max="1"/></override>
  </split>
</scenario>
