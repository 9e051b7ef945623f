<?xml version="1.0" encoding="UTF-8"?>
<!-- Procedural surface effects and their ablation (paper, sections 3.3 and
     5.3: the car experiment with and without "dirt, smudges, rust, dents").
     A car, a crate and a ball under outdoor HDRIs; dirt on the car and the
     crate, rust on the metal ball surfaces, scratches on the car paint and,
     in one scene out of four, icing on whatever accepts it.  Which material
     may wear which effect comes from the database (materials_db: metals
     accept rust and scratches, car paints dirt, scratches and icing, ...).

     Every parameter has an explicit coordinate, so adding or removing an
     effect moves nothing else.  The variants render the same dataset with
     every other value bit-identical: no-dirt and no-rust switch one effect
     off, clean switches all four off, dust keeps the dirt but fixes its
     amount low. -->
<scenario format="1" name="effects-ablation"
          description="Objects with dirt, rust, scratches and icing, and variants without them">
  <sampling samples="32" seed="53" sequence="sobol-owen"/>
  <order by="environment car.model"/>
  <image width="320" height="240" spp="32"/>

  <object name="car">
    <model coord="0" classes="car"/>
    <yaw coord="1"><uniform min="-20" max="20"/></yaw>
    <material slot="paint" coord="2" tags="car_paint"/>
    <material slot="*" coord="3"/>
  </object>
  <object name="crate">
    <model coord="4" classes="crate"/>
    <x coord="5"><uniform min="0.4" max="1.4"/></x>
    <y coord="6"><uniform min="-2.6" max="-2"/></y>
    <z coord="7"><fixed value="-0.45"/></z>
    <yaw coord="8"><uniform min="0" max="90"/></yaw>
    <material slot="*" coord="9"/>
  </object>
  <object name="ball">
    <model coord="10" classes="ball"/>
    <x coord="11"><uniform min="-1.6" max="-0.6"/></x>
    <y coord="12"><uniform min="2" max="2.5"/></y>
    <z coord="13"><fixed value="-0.42"/></z>
    <scale coord="14"><fixed value="3"/></scale>
    <material slot="*" coord="15" tags="metal"/>
  </object>

  <environment coord="16" tags="outdoor">
    <rotation coord="17"><uniform min="0" max="360"/></rotation>
  </environment>
  <camera>
    <azimuth coord="18"><uniform min="-60" max="60"/></azimuth>
    <elevation coord="19"><uniform min="5" max="35"/></elevation>
    <distance coord="20"><uniform min="7" max="9"/></distance>
    <target_z coord="21"><fixed value="-0.3"/></target_z>
    <fov coord="22"><fixed value="50"/></fov>
  </camera>

  <effect name="dirt" type="dirt" classes="car crate">
    <probability coord="23" value="0.9"/>
    <amount coord="24"><uniform min="0.1" max="0.8"/></amount>
    <scale coord="25"><loguniform min="0.05" max="0.4"/></scale>
    <contrast coord="26"><uniform min="0.3" max="0.9"/></contrast>
    <seed coord="27"><uniform min="0" max="100000"/></seed>
    <extent-max coord="28"><uniform min="0.3" max="1"/></extent-max>
  </effect>
  <effect name="rust" type="rust" objects="ball crate">
    <amount coord="29"><uniform min="0.2" max="0.9"/></amount>
    <scale coord="30"><loguniform min="0.02" max="0.1"/></scale>
  </effect>
  <effect name="scratches" type="scratches" materials="car_paint_red car_paint_blue car_paint_white">
    <amount coord="31"><uniform min="0" max="0.6"/></amount>
    <angle coord="32"><uniform min="0" max="180"/></angle>
  </effect>
  <effect name="icing" type="icing" space="world">
    <probability coord="33" value="0.25"/>
    <amount coord="34"><uniform min="0.2" max="0.7"/></amount>
  </effect>

  <variant name="no-dirt" description="the same scenes without dirt"><disable effect="dirt"/></variant>
  <variant name="no-rust" description="the same scenes without rust"><disable effect="rust"/></variant>
  <variant name="clean" description="the same scenes without any effect">
    <disable effect="dirt"/><disable effect="rust"/><disable effect="scratches"/><disable effect="icing"/>
  </variant>
  <variant name="dust" description="a light dust instead of dirt">
    <set param="effect.dirt.amount" value="0.15"/>
  </variant>
</scenario>
