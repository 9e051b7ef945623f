<?xml version="1.0" encoding="UTF-8"?>
<scenario format="1" name="schema-attribute">
  <sampling samples="4" sequence="halton"/>
  <camera>
    <fov><fixed value="40"/></fov>
  </camera>
</scenario>
