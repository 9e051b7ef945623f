#!/usr/bin/python3
"""Render the image processing contact sheet docs/images/post-gallery.png.

One scene of scenarios/post-ablation.xml's "clean" variant (sampled with the
synthpipe CLI against the bundled materials_db) is written again with one
<post> element per tile (docs/format-scene.md#post), each effect alone with
values chosen to show it at tile size, rendered with the CLI and assembled
with oiiotool (openimageio-tools).  The first tile is the scene without
<post>.

    /usr/bin/python3 scripts/gen_post_gallery.py [--synthpipe build/synthpipe]
        [--out docs/images/post-gallery.png] [--work DIR]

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

# label, the <post> elements of the tile
TILES = [
    ("none", ""),
    ("distortion", '<post type="distortion" model="brown" k1="-0.45" k2="0.12" k3="0" k4="0" '
                   'k5="0" k6="0" p1="0" p2="0"/>'),
    ("fisheye", '<post type="distortion" model="fisheye" k1="0.3" k2="0.05" k3="0" k4="0"/>'),
    ("chromatic-aberration", '<post type="chromatic-aberration" red-scale="1.02" '
                             'blue-scale="0.98"/>'),
    ("defocus", '<post type="defocus" focus="8" radius="6"/>'),
    ("motion-blur", '<post type="motion-blur" length="14" angle="20"/>'),
    ("blur", '<post type="blur" sigma="2"/>'),
    ("longitudinal-ca", '<post type="longitudinal-ca" red-sigma="2.5" green-sigma="0" '
                        'blue-sigma="2.5"/>'),
    ("vignetting", '<post type="vignetting" strength="0.8" exponent="2"/>'),
    ("exposure +1", '<post type="exposure" ev="1"/>'),
    ("noise ISO 6400", '<post type="noise" iso="6400" full-well="6000" read-noise="6" '
                       'seed="1"/>'),
    ("hot-pixels", '<post type="hot-pixels" fraction="0.003" value="4" seed="2"/>'),
    ("bayer", '<post type="bayer"/>'),
    ("white-balance", '<post type="white-balance" red="1.3" green="1" blue="0.75"/>'),
    ("tone gamma 1.6", '<post type="tone" curve="gamma" gamma="1.6"/>'),
    ("saturation 0.3", '<post type="saturation" saturation="0.3"/>'),
    ("jpeg q8", '<post type="jpeg" quality="8"/>'),
    ("all (realistic)", '<post type="distortion" model="brown" k1="-0.2" k2="0.05" k3="0" '
                        'k4="0" k5="0" k6="0" p1="0" p2="0"/>'
                        '<post type="chromatic-aberration" red-scale="1.004" blue-scale="0.996"/>'
                        '<post type="blur" sigma="0.6"/>'
                        '<post type="vignetting" strength="0.35" exponent="2"/>'
                        '<post type="noise" iso="1600" full-well="10000" read-noise="3" seed="3"/>'
                        '<post type="jpeg" quality="70"/>'),
]
COLUMNS = 6


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--synthpipe", default=os.path.join(ROOT, "build", "synthpipe"))
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "images", "post-gallery.png"))
    ap.add_argument("--work")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory(dir=args.work) as tmp:
        sampled = os.path.join(tmp, "sampled")
        subprocess.run([args.synthpipe, "sample", SCENARIO, "--db", DB, "--out", sampled,
                        "--variant", "clean", "--range", "0:1"], check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        src = os.path.join(sampled, "scene_00000000.xml")
        text = open(src).read()
        head, tail = text.rsplit("</scene>", 1)
        scenes = os.path.join(tmp, "scenes")
        os.makedirs(scenes)
        files = []
        for i, (_, post) in enumerate(TILES):
            body = head.replace('index="0"', 'index="%d"' % i, 1)
            path = os.path.join(scenes, "scene_%08d.xml" % i)
            with open(path, "w") as f:
                f.write(body + post + "\n</scene>" + tail)
            files.append(path)
        images = os.path.join(tmp, "images")
        subprocess.run([args.synthpipe, "render", *files, "--db", DB, "--out", images,
                        "--quiet"], check=True)
        tiles = []
        for i, path in enumerate(files):
            stem = os.path.join(images, os.path.basename(path)[:-4])
            tiles.append(stem + (".jpg" if os.path.exists(stem + ".jpg") else ".png"))
            if os.path.exists(FONT):   # labels need a font (fonts-dejavu-core)
                tiles += ["--text:x=4:y=14:size=12:color=1,1,1:font=" + FONT, TILES[i][0]]
        rows = (len(TILES) + COLUMNS - 1) // COLUMNS
        out_tmp = args.out + ".tmp.png"
        subprocess.run(["oiiotool", *tiles, "--mosaic:pad=2", "%dx%d" % (COLUMNS, rows),
                        "-o", out_tmp], check=True)
        os.replace(out_tmp, args.out)
    print(args.out)


if __name__ == "__main__":
    sys.exit(main())
