<?xml version="1.0" encoding="UTF-8"?>
<scenario format="1" name="effect-unknown-tag">
  <sampling samples="4"/>
  <object name="car"><model classes="car"/><material slot="*"/></object>
  <effect name="d" type="dirt" tags="kryptonite"/>
</scenario>
