<?xml version="1.0" encoding="UTF-8"?>
<!-- The image processing stage (docs/post.md) and its ablation (paper,
     Table 3 style): a car under the bundled HDRIs seen through a randomised
     KITTI-like lens and sensor: barrel distortion, lateral chromatic
     aberration, a little blur, vignetting, shot and read noise in nine scenes
     out of ten, JPEG compression.

     Every post parameter has an explicit coordinate, so the variants render
     the same dataset with every other value bit-identical: no-lens drops the
     distortion and the chromatic aberration, no-noise the sensor noise, clean
     all image processing (scripts/gen_post_gallery.py starts from it). -->
<scenario format="1" name="post-ablation"
          description="a car seen through a randomised camera: lens, blur, sensor noise, JPEG">
  <sampling samples="32" seed="2026" sequence="sobol-owen"/>
  <image width="320" height="240" spp="32"/>
  <camera>
    <elevation coord="0"><uniform min="5" max="30"/></elevation>
    <azimuth coord="1"><uniform min="0" max="360"/></azimuth>
    <distance coord="2"><uniform min="5.5" max="7.5"/></distance>
    <target_z><fixed value="0.7"/></target_z>
  </camera>
  <object name="car">
    <model coord="3" classes="car"/>
    <material slot="*" coord="4"/>
  </object>
  <environment coord="5">
    <rotation coord="6"><uniform min="0" max="360"/></rotation>
  </environment>
  <post name="lens" type="distortion" model="brown">
    <k1 coord="10"><uniform min="-0.4" max="-0.15"/></k1>
    <k2 coord="11"><uniform min="0.02" max="0.2"/></k2>
    <p1 coord="12"><uniform min="-0.002" max="0.002"/></p1>
  </post>
  <post name="fringe" type="chromatic-aberration">
    <red-scale coord="13"><uniform min="1" max="1.006"/></red-scale>
    <blue-scale coord="14"><uniform min="0.994" max="1"/></blue-scale>
  </post>
  <post name="soft" type="blur"><sigma coord="15"><uniform min="0.3" max="1.2"/></sigma></post>
  <post name="vignette" type="vignetting">
    <strength coord="16"><uniform min="0.1" max="0.5"/></strength>
  </post>
  <post name="sensor" type="noise">
    <probability coord="17" value="0.9"/>
    <iso coord="18"><loguniform min="100" max="3200"/></iso>
  </post>
  <post name="jpg" type="jpeg"><quality coord="19"><uniform min="55" max="95"/></quality></post>
  <variant name="no-lens" description="the same samples through a pinhole">
    <disable post="lens"/><disable post="fringe"/>
  </variant>
  <variant name="no-noise" description="the same samples without sensor noise">
    <disable post="sensor"/>
  </variant>
  <variant name="clean" description="the same samples without any image processing">
    <disable post="lens"/><disable post="fringe"/><disable post="soft"/>
    <disable post="vignette"/><disable post="sensor"/><disable post="jpg"/>
  </variant>
</scenario>
