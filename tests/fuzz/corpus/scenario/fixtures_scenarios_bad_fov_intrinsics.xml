<?xml version="1.0" encoding="UTF-8"?>
<scenario format="1" name="fov-intrinsics">
  <sampling samples="4"/>
  <camera>
    <azimuth><uniform min="0" max="360"/></azimuth>
    <fov><fixed value="40"/></fov>
    <intrinsics fx="280" fy="280" cx="128" cy="128"/>
  </camera>
</scenario>
