<?xml version="1.0" encoding="UTF-8"?>
<!-- Counts, instances and placement (docs/format-scenario.md#worked-example-placement):
     2 to 4 cars along a lane, up to 6 crates as unlabelled distractors in an
     L-shaped yard, a table with up to 3 cups on its top, the camera aimed at
     the annotated group and resampled until every annotated object is in the
     frame and at least 40 % visible. -->
<scenario format="1" name="placement" description="Instances placed on the ground, on a lane and on a table">
  <sampling samples="32" seed="4" sequence="sobol-owen"/>
  <image width="320" height="240" spp="16"/>

  <object name="car" max="4">                                   <!-- 4 slots -->
    <model classes="car"/>                                      <!-- x0..x3 -->
    <count><choice values="2 3 4"/></count>                     <!-- x4 -->
    <yaw><choice values="0 180"/></yaw>                         <!-- x5..x8: along or against the lane -->
    <place spacing="0.8"><polyline points="-12 -1.75 0 -1.75 9 2.5" width="0.5"/></place>  <!-- s x9..x12, t x13..x16 -->
    <material slot="*"/>                                        <!-- x17..x20 -->
  </object>

  <object name="crate" max="6" annotated="false">              <!-- distractors -->
    <model classes="crate"/>                                    <!-- x21..x26 -->
    <count><uniform min="-0.5" max="6.49"/></count>             <!-- x27: 0..6 -->
    <yaw><uniform min="0" max="360"/></yaw>                     <!-- x28..x33 -->
    <scale><uniform min="0.6" max="1.2"/></scale>               <!-- x34..x39 -->
    <place spacing="0.1"><polygon points="2 3 7 3 7 5 4 5 4 8 2 8"/></place>  <!-- x40..x45, x46..x51 -->
    <material slot="*"/>                                        <!-- x52..x57 -->
  </object>

  <object name="table">
    <model ids="table"/>                                        <!-- x58 -->
    <yaw><uniform min="0" max="360"/></yaw>                     <!-- x59 -->
    <place><disk center="-5 5" radius="1.5"/></place>           <!-- x60, x61 -->
    <material slot="*"/>                                        <!-- x62 -->
  </object>

  <object name="cup" max="3">
    <model classes="cup"/>                                      <!-- x63..x65 -->
    <count><choice values="1 2 3"/></count>                     <!-- x66 -->
    <yaw><uniform min="0" max="360"/></yaw>                     <!-- x67..x69 -->
    <place spacing="0.03"><on object="table"/></place>          <!-- x70..x72, x73..x75 -->
    <material slot="*"/>                                        <!-- x76..x78 -->
  </object>

  <environment tags="outdoor">                                  <!-- x79 -->
    <rotation><uniform min="0" max="360"/></rotation>           <!-- x80 -->
  </environment>

  <camera aim="group">
    <azimuth><uniform min="0" max="360"/></azimuth>             <!-- x81 -->
    <elevation><uniform min="15" max="45"/></elevation>         <!-- x82 -->
    <distance><uniform min="14" max="22"/></distance>           <!-- x83 -->
    <target_z><fixed value="0"/></target_z>                     <!-- x84: offset from the aim point -->
    <fov><fixed value="50"/></fov>                              <!-- x85 -->
    <framing inside="true" visible="0.4" attempts="12"/>
  </camera>

  <variant name="four-cars"><set param="car.count" value="4"/></variant>
</scenario>
