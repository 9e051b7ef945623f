<?xml version="1.0" encoding="UTF-8"?>
<!-- Procedural effects over tests/fixtures/effects_db (test_scenario.c,
     test_sampler.c): explicit coordinates for the objects, automatic ones
     for the effects' parameters. -->
<scenario format="1" name="effects">
  <sampling samples="64" seed="3" sequence="sobol-owen"/>
  <object name="car">
    <model coord="0" classes="car"/>
    <material slot="*" coord="1"/>
  </object>
  <object name="box">
    <model coord="2" classes="crate sign"/>
    <x coord="3"><uniform min="2" max="3"/></x>
    <material slot="*" coord="4"/>
  </object>
  <effect name="grime" type="dirt" classes="car crate" color="0.2 0.1 0.05">
    <probability value="0.75"/>
    <amount><uniform min="0" max="0.8"/></amount>
    <scale coord="9"><loguniform min="0.05" max="0.5"/></scale>
    <seed><uniform min="0" max="1000"/></seed>
    <extent-min><fixed value="0"/></extent-min>
    <extent-max><uniform min="0.3" max="1"/></extent-max>
  </effect>
  <effect name="rust" type="rust" objects="box" tags="metal" space="world">
    <amount><fixed value="0.6"/></amount>
  </effect>
  <effect name="scuffs" type="scratches" materials="steel paint">
    <angle><choice values="0 90"/></angle>
  </effect>
  <effect name="frost" type="icing"/>
  <split name="all" samples="64"/>
  <split name="lowdirt" samples="16"><set param="effect.grime.amount" value="0.1"/></split>
  <variant name="no-grime"><disable effect="grime"/></variant>
  <variant name="no-rust-no-grime"><disable effect="rust"/><disable effect="grime"/></variant>
  <variant name="grime-always"><set param="effect.grime.on" value="1"/></variant>
  <variant name="grime-thin"><override param="effect.grime.amount"><uniform min="0" max="0.1"/></override></variant>
</scenario>
