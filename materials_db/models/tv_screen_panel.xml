<?xml version="1.0" encoding="UTF-8"?>
<model id="tv_screen_panel" name="TV screen panel" class="tv" tags="indoor">
  <mesh file="meshes/tv_screen_panel.spm"/>
  <slot name="screen" target="tv_screen"/>
</model>
