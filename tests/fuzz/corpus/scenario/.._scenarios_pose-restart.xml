<?xml version="1.0" encoding="UTF-8"?>
<!-- Pose estimation data (paper, section 3.1): the sequence restarts for
     every model, so every model is seen from exactly the same cameras under
     the same lighting; only the model (iterated one by one, not sampled)
     and its materials differ.  64 samples per model. -->
<scenario format="1" name="pose-restart"
          description="Same cameras and lighting for every model">
  <sampling samples="64" seed="7" sequence="sobol" restart="object.model"/>
  <image width="256" height="256" spp="32"/>

  <object name="object">
    <model classes="crate ball cup book tv"/>
    <material slot="*"/>
  </object>

  <camera>
    <azimuth><uniform min="0" max="360"/></azimuth>
    <elevation><uniform min="0" max="70"/></elevation>
    <distance><fixed value="3"/></distance>
    <intrinsics fx="280" fy="280" cx="128" cy="128"/>
  </camera>

  <environment ids="studio courtyard">
    <rotation><uniform min="0" max="360"/></rotation>
  </environment>

  <light name="key" type="sun">
    <azimuth><uniform min="0" max="360"/></azimuth>
    <elevation><uniform min="20" max="70"/></elevation>
    <strength><fixed value="2"/></strength>
  </light>
</scenario>
