<?xml version="1.0" encoding="UTF-8"?>
<scenario format="1" name="effect-param">
  <sampling samples="4"/>
  <param name="effect.dirt.amount"><uniform min="0" max="0.8"/></param>
  <effect name="rust" type="rust"><depth><fixed value="1"/></depth></effect>
  <effect name="ice" type="icing"><amount/></effect>
  <effect name="mud" type="mud"/>
</scenario>
