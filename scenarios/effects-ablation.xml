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
    <yaw coord="1"><uniform min="0" max="360"/></yaw>
    <material slot="paint" coord="2" tags="car_paint"/>
  </object>
  <object name="crate">
    <model coord="3" classes="crate"/>
    <x coord="4"><uniform min="1.6" max="2.2"/></x>
    <y coord="5"><uniform min="-1.6" max="-1"/></y>
    <z coord="6"><fixed value="-0.7"/></z>
    <yaw coord="7"><uniform min="0" max="90"/></yaw>
    <material slot="*" coord="8"/>
  </object>
  <object name="ball">
    <model coord="9" classes="ball"/>
    <x coord="10"><uniform min="1.5" max="2.1"/></x>
    <y coord="11"><uniform min="1.1" max="1.7"/></y>
    <z coord="12"><fixed value="-0.67"/></z>
    <scale coord="13"><fixed value="3"/></scale>
    <material slot="*" coord="14" tags="metal"/>
  </object>

  <environment coord="15" tags="outdoor">
    <rotation coord="16"><uniform min="0" max="360"/></rotation>
  </environment>
  <camera>
    <azimuth coord="17"><uniform min="-40" max="40"/></azimuth>
    <elevation coord="18"><uniform min="5" max="35"/></elevation>
    <distance coord="19"><uniform min="6" max="8"/></distance>
    <target_z coord="20"><fixed value="-0.3"/></target_z>
    <fov coord="21"><fixed value="50"/></fov>
  </camera>

  <effect name="dirt" type="dirt" classes="car crate">
    <probability coord="22" value="0.9"/>
    <amount coord="23"><uniform min="0.1" max="0.8"/></amount>
    <scale coord="24"><loguniform min="0.05" max="0.4"/></scale>
    <contrast coord="25"><uniform min="0.3" max="0.9"/></contrast>
    <seed coord="26"><uniform min="0" max="100000"/></seed>
    <extent-max coord="27"><uniform min="0.3" max="1"/></extent-max>
  </effect>
  <effect name="rust" type="rust" objects="ball crate">
    <amount coord="28"><uniform min="0.2" max="0.9"/></amount>
    <scale coord="29"><loguniform min="0.02" max="0.1"/></scale>
  </effect>
  <effect name="scratches" type="scratches" materials="car_paint_red car_paint_blue car_paint_white">
    <amount coord="30"><uniform min="0" max="0.6"/></amount>
    <angle coord="31"><uniform min="0" max="180"/></angle>
  </effect>
  <effect name="icing" type="icing" space="world">
    <probability coord="32" value="0.25"/>
    <amount coord="33"><uniform min="0.2" max="0.7"/></amount>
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
