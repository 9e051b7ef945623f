<?xml version="1.0" encoding="UTF-8"?>
<scenario format="1" name="bad-effects">
  <sampling samples="4"/>
  <object name="o"><model classes="car"/><material slot="*"/></object>
  <effect name="dirt" type="dirt" objects="o ghost" color="0.1 0.1">
    <amount><uniform min="0" max="1.5"/></amount>
    <scale><uniform min="0" max="1"/></scale>
    <probability value="1.2"/>
    <seed><fixed value="-1"/></seed>
  </effect>
  <effect name="dirt" type="rust" color="0 -1 0"/>
  <effect name="a.b" type="icing"/>
  <!-- line 13 -->
  <variant name="v">
    <disable effect="mud"/>
    <disable effect="dirt"/>
    <disable effect="dirt"/>
    <set param="effect.dirt.amount" value="2"/>
  </variant>
</scenario>
