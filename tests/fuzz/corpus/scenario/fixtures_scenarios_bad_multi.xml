<?xml version="1.0" encoding="UTF-8"?>
<scenario format="1" name="multi">
  <sampling samples="4" restart="car.yaw"/>
  <order by="car.model camera.zoom"/>
  <object name="car">
    <model classes="car"/>
    <yaw coord="3"><uniform min="0" max="360"/></yaw>
  </object>
  <object name="car">
    <model classes="tire"/>
    <material slot="paint">
      <palette><color rgb="0.1 0.1 0.1" weight="0"/><color rgb="0.2 0.2 0.2" weight="0"/></palette>
    </material>
  </object>
  <camera>
    <elevation coord="3"><uniform min="80" max="10"/></elevation>
    <distance><loguniform min="-1" max="4"/></distance>
  </camera>
  <light name="sun" type="sun">
    <power><fixed value="100"/></power>
  </light>
  <param name="user.level"><tabular values="1 2" weights="0 0"/></param>
  <split name="a" samples="2">
    <override param="camera.fov"><fixed value="30"/></override>
  </split>
</scenario>
