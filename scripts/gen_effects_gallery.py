#!/usr/bin/python3
"""Render the surface-effects contact sheet docs/images/effects-gallery.png.

Rows are the four effects (dirt, rust, scratches, icing), columns the amount
0, 0.25, 0.5, 0.75, 1; every other parameter is the effect's default except
where ROWS says otherwise.  The script writes the scene descriptions itself
(docs/format-scene.md, with <effect> elements in the slot; docs/effects.md),
renders them with the synthpipe CLI against the bundled materials_db and
assembles the sheet with oiiotool (openimageio-tools).

    /usr/bin/python3 scripts/gen_effects_gallery.py [--synthpipe build/synthpipe]
        [--out docs/images/effects-gallery.png] [--tile 160] [--spp 32] [--work DIR]

Deterministic: the same build gives the same sheet.
"""
import argparse
import math
import os
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ET

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DB = os.path.join(ROOT, "materials_db")
FONT = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf"
AMOUNTS = [0.0, 0.25, 0.5, 0.75, 1.0]

# effect, material, shape, object yaw (degrees), extra attributes
ROWS = [
    ("dirt", "plastic_white", "sphere", 0, {"scale": "0.25", "extent-max": "0.7", "seed": "3"}),
    ("rust", "steel_brushed", "sphere", 0, {"scale": "0.15", "seed": "5"}),
    ("scratches", "car_paint_red", "cube", 30, {"scale": "0.25", "contrast": "0.8",
                                                 "angle": "30", "seed": "7"}),
    ("icing", "car_paint_blue", "sphere", 0, {"scale": "0.2", "seed": "11"}),
]

PARAMS = ["metallic", "roughness", "specular", "ior", "transmission"]
DEFAULTS = {"base_color": "0.8 0.8 0.8", "metallic": "0", "roughness": "0.5",
            "specular": "0.5", "ior": "1.45", "transmission": "0", "alpha": "1"}


def material(mid):
    """The material's constant parameters (the gallery uses untextured ones)."""
    root = ET.parse(os.path.join(DB, "materials", mid + ".xml")).getroot()
    vals = dict(DEFAULTS)
    for el in root:
        if el.tag in vals and el.find("texture") is None:
            vals[el.tag] = el.get("value")
    return vals


def normalize(v):
    n = math.sqrt(sum(c * c for c in v))
    return [c / n for c in v]


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def fmt(v):
    return " ".join(repr(float(c)) for c in v)


def scene(index, effect, mid, shape, yaw, extra, amount, tile, spp):
    pos, target, up = [2.0, -1.6, 1.2], [0.0, 0.0, 0.0], [0.0, 0.0, 1.0]
    back = normalize([p - t for p, t in zip(pos, target)])
    right = normalize(cross(up, back))
    up2 = cross(back, right)
    cam = [right[0], up2[0], back[0], pos[0], right[1], up2[1], back[1], pos[1],
           right[2], up2[2], back[2], pos[2], 0, 0, 0, 1]
    c, s = math.cos(math.radians(yaw)), math.sin(math.radians(yaw))
    xf = [c, -s, 0, 0, s, c, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]
    m = material(mid)
    attrs = " ".join('%s="%s"' % kv for kv in sorted(extra.items()))
    return f"""<?xml version="1.0" encoding="UTF-8"?>
<scene format="1" scenario="effects-gallery" database="synthpipe default" index="{index}">
  <sample sequence="sobol" seed="0" point="{index}" dimensions="1">0</sample>
  <parameters/>
  <image width="{tile}" height="{tile}" spp="{spp}" max_bounces="4"/>
  <camera projection="perspective" fov="32">
    <position>{fmt(pos)}</position>
    <target>{fmt(target)}</target>
    <up>{fmt(up)}</up>
    <matrix>{fmt(cam)}</matrix>
  </camera>
  <environment id="studio" file="hdri/studio.exr" rotation="0" intensity="1"/>
  <object name="thing" instance="1" model="gallery" class="ball" class_id="8">
    <primitive shape="{shape}" size="1"/>
    <transform>{fmt(xf)}</transform>
    <slot name="surface" material="{mid}" rule="fixed">
      <base_color value="{m['base_color']}"/>
      <metallic value="{m['metallic']}"/>
      <roughness value="{m['roughness']}"/>
      <specular value="{m['specular']}"/>
      <ior value="{m['ior']}"/>
      <transmission value="{m['transmission']}"/>
      <emission color="0 0 0" strength="0"/>
      <alpha value="{m['alpha']}"/>
      <normal strength="1"/>
      <effect type="{effect}" amount="{amount!r}" {attrs}/>
    </slot>
  </object>
</scene>
"""


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--synthpipe", default=os.path.join(ROOT, "build", "synthpipe"))
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "images", "effects-gallery.png"))
    ap.add_argument("--tile", type=int, default=160)
    ap.add_argument("--spp", type=int, default=32)
    ap.add_argument("--work", help="keep the scenes and renders in this folder")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory(prefix="fx-gallery-") as tmp:
        if args.work:
            tmp = args.work
        scenes, images = os.path.join(tmp, "scenes"), os.path.join(tmp, "images")
        os.makedirs(scenes, exist_ok=True)
        files = []
        index = 0
        for effect, mid, shape, yaw, extra in ROWS:
            for a in AMOUNTS:
                path = os.path.join(scenes, "scene_%08d.xml" % index)
                with open(path, "w") as f:
                    f.write(scene(index, effect, mid, shape, yaw, extra, a, args.tile, args.spp))
                files.append(path)
                index += 1
        subprocess.run([args.synthpipe, "render", *files, "--db", DB, "--out", images,
                        "--quiet"], check=True)
        tiles = []
        for i, path in enumerate(files):
            png = os.path.join(images, os.path.basename(path)[:-4] + ".png")
            row, col = divmod(i, len(AMOUNTS))
            label = "%s %.2f" % (ROWS[row][0], AMOUNTS[col])
            tiles.append(png)
            if os.path.exists(FONT):   # labels need a font (fonts-dejavu-core)
                tiles += ["--text:x=4:y=14:size=12:color=1,1,1:font=" + FONT, label]
        out_tmp = args.out + ".tmp.png"
        subprocess.run(["oiiotool", *tiles, "--mosaic:pad=2", "%dx%d" % (len(AMOUNTS), len(ROWS)),
                        "-o", out_tmp], check=True)
        os.replace(out_tmp, args.out)
    print(args.out)


if __name__ == "__main__":
    sys.exit(main())
