<?xml version="1.0" encoding="UTF-8"?>
<scenario format="1" name="duplicate-object">
  <sampling samples="4"/>
  <object name="car">
    <model classes="car"/>
  </object>
  <object name="sign">
    <model classes="road_sign"/>
  </object>
  <object name="car">
    <model classes="tire"/>
  </object>
</scenario>
