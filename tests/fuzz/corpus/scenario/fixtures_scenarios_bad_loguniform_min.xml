<?xml version="1.0" encoding="UTF-8"?>
<scenario format="1" name="loguniform-min">
  <sampling samples="4"/>
  <environment>
    <intensity><loguniform min="0" max="2"/></intensity>
  </environment>
</scenario>
