<?xml version="1.0" encoding="UTF-8"?>
<!-- Every model of the database, every slot filled by slot="*"; furniture
     with a slot-specific rule and a filtered catch-all. -->
<scenario format="1" name="compat">
  <sampling samples="1000" seed="17" sequence="sobol-owen"/>
  <object name="any">
    <model/>
    <material slot="*"/>
  </object>
  <object name="furniture">
    <model classes="chair table crate"/>
    <material slot="seat" tags="fabric"/>
    <material slot="*" ids="oak_planks walnut pine"/>
  </object>
  <environment/>
</scenario>
