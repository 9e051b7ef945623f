<?xml version="1.0" encoding="UTF-8"?>
<material id="book_cover_blue_cloth" name="Blue cloth book cover" kind="targeted" targets="book_cover">
  <base_color><texture file="textures/book_cover.png" colorspace="srgb"/></base_color>
  <metallic value="0"/>
  <roughness value="0.8"/>
  <specular value="0.35"/>
  <ior value="1.45"/>
  <transmission value="0"/>
  <alpha value="1"/>
</material>
