<?xml version="1.0" encoding="UTF-8"?>
<scenario format="1" name="malformed">
  <sampling samples="4"/>
  <camera>
    <fov><fixed value="40"/></fov>
</scenario>
