<?xml version="1.0" encoding="UTF-8"?>
<scenario format="1" name="splits">
  <sampling samples="50" seed="3"/>
  <object name="obj">
    <model classes="crate ball"/>
    <material slot="*"/>
  </object>
  <camera>
    <fov><uniform min="30" max="60"/></fov>
  </camera>
  <param name="user.x"><uniform min="0" max="1"/></param>
  <split name="train" samples="100" pool="train" seed="9">
    <override param="camera.fov"><choice values="30 40"/></override>
    <set param="user.x" value="2"/>
  </split>
  <split name="val" samples="20" pool="val test"/>
  <split name="test" samples="30" offset="1000"/>
  <split name="extra"/>
  <variant name="crates" description="only crates">
    <override param="obj.model" ids="crate"><weight id="crate" value="2"/></override>
  </variant>
  <variant name="wide"><set param="camera.fov" value="90"/></variant>
</scenario>
