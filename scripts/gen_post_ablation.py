#!/usr/bin/python3
"""Render the ablation pair docs/images/post-ablation.png (docs/post.md).

Sample 8 of scenarios/post-ablation.xml (barrel distortion, lateral chromatic
aberration, blur, vignetting, noise at ISO 2941, JPEG) and the same sample of
its "clean" variant (every <post> disabled, everything else bit-identical).
The processed scene is rendered once with the synthpipe CLI (its lens makes
the render overscanned, docs/post.md#overscan); the clean picture is made
from that render's EXR by `synthpipe post` with the clean scene (the bytes
`synthpipe render` of the clean scene would write, but for its EXR).  The sheet, made
with oiiotool (openimageio-tools): the two pictures, and below them the same
crop of both at 3.2x (box filter).

    /usr/bin/python3 scripts/gen_post_ablation.py [--synthpipe build/synthpipe]
        [--out docs/images/post-ablation.png] [--work DIR]

Deterministic: the same build gives the same sheet.
"""
import argparse
import os
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DB = os.path.join(ROOT, "materials_db")
SCENARIO = os.path.join(ROOT, "scenarios", "post-ablation.xml")
FONT = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf"
INDEX = 8
CROP = "100x80+110+90"   # WxH+X+Y of the 320x240 pictures


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--synthpipe", default=os.path.join(ROOT, "build", "synthpipe"))
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "images", "post-ablation.png"))
    ap.add_argument("--work")
    args = ap.parse_args()
    sp = args.synthpipe
    rng = "%d:%d" % (INDEX, INDEX + 1)
    with tempfile.TemporaryDirectory(dir=args.work) as tmp:
        clean, post = os.path.join(tmp, "clean"), os.path.join(tmp, "post")
        subprocess.run([sp, "sample", SCENARIO, "--db", DB, "--out", clean, "--variant", "clean",
                        "--range", rng, "--quiet"], check=True)
        subprocess.run([sp, "sample", SCENARIO, "--db", DB, "--out", post, "--range", rng,
                        "--quiet"], check=True)
        r_clean, r_post = os.path.join(tmp, "render-clean"), os.path.join(tmp, "render-post")
        subprocess.run([sp, "render", post, "--db", DB, "--out", r_post, "--quiet"],
                       check=True)
        subprocess.run([sp, "post", clean, "--in", r_post, "--out", r_clean, "--db", DB,
                        "--quiet"], check=True)
        name = "scene_%08d" % INDEX
        a = os.path.join(r_clean, name + ".png")
        b = os.path.join(r_post, name + ".jpg")
        label = []
        if os.path.exists(FONT):   # labels need a font (fonts-dejavu-core)
            label = lambda t: ["--text:x=6:y=16:size=13:color=1,1,1:font=" + FONT, t]
        else:
            label = lambda t: []
        zoom = lambda p: [p, "--cut", CROP, "--resize:filter=box", "320x256"]
        cmd = ["oiiotool", "--nosoftwareattrib",
               a, *label("without <post> (variant clean)"),
               b, *label("with <post> (base scenario): ISO 2941, JPEG q%s" %
                         open(os.path.join(post, name + ".xml")).read()
                         .split('type="jpeg" quality="')[1].split(".")[0]),
               *zoom(a), *label("crop, 3.2x"),
               *zoom(b), *label("crop, 3.2x"),
               "--mosaic:pad=2", "2x2"]
        out_tmp = args.out + ".tmp.png"
        subprocess.run(cmd + ["-o", out_tmp], check=True)
        os.replace(out_tmp, args.out)
    print(args.out)


if __name__ == "__main__":
    sys.exit(main())
