<?xml version="1.0" encoding="UTF-8"?>
<scenario format="1" name="coord-twice">
  <sampling samples="4"/>
  <camera>
    <azimuth coord="2"><uniform min="0" max="360"/></azimuth>
    <elevation><uniform min="0" max="60"/></elevation>
    <distance coord="2"><uniform min="2" max="4"/></distance>
  </camera>
</scenario>
