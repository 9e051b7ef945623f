<?xml version="1.0" encoding="UTF-8"?>
<material id="book_cover_red_paper" name="Red paper book cover" kind="targeted" targets="book_cover">
  <base_color value="0.5 0.06 0.05"/>
  <metallic value="0"/>
  <roughness value="0.6"/>
  <specular value="0.4"/>
  <ior value="1.45"/>
  <transmission value="0"/>
  <alpha value="1"/>
</material>
