<?xml version="1.0" encoding="UTF-8"?>
<scenario format="1" name="effect-extent">
  <sampling samples="4"/>
  <object name="car"><model classes="car"/><material slot="*"/></object>
  <effect name="d" type="dirt">
    <extent-min><uniform min="0" max="0.5"/></extent-min>
    <extent-max><uniform min="0.5" max="1"/></extent-max>
  </effect>
  <variant name="overlap"><override param="effect.d.extent-max"><uniform min="0.4" max="1"/></override></variant>
  <variant name="low"><set param="effect.d.extent-min" value="0.6"/></variant>
</scenario>
