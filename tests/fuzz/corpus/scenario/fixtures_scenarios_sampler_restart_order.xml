<?xml version="1.0" encoding="UTF-8"?>
<!-- Restart per model together with a render order by model and
     environment: the order keys must use the iterated model.  cup has
     weight 0, yet gets its 16 samples (restart ignores weights). -->
<scenario format="1" name="restart-order">
  <sampling samples="16" seed="3" sequence="sobol-owen" restart="obj.model"/>
  <order by="obj.model environment"/>
  <object name="obj">
    <model classes="crate ball cup"><weight id="cup" value="0"/></model>
    <material slot="*"/>
  </object>
  <environment ids="studio city"/>
  <camera>
    <azimuth><uniform min="0" max="360"/></azimuth>
  </camera>
</scenario>
