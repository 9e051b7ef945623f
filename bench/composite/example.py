# SPDX-License-Identifier: GPL-3.0-or-later
"""The worked example of docs/compositing.md and the compositing cost of
bench/README.md: the bundled car on a shadow catcher, composited into a
"photo" that synthpipe renders from the bundled city HDRI with a known K.

usage: example.py SYNTHPIPE SOURCE_DIR WORKDIR [--pictures DOCS_IMAGES]

Prints the render times with and without the <background>, at 128 and at 1
sample per pixel (at 1 spp the difference is the compositing: reading the
photo, the layers, writing the extra outputs), and the composite's rel_mad
against the full render (linear, on the car and its shadow).
"""

import os
import re
import shutil
import subprocess
import sys
import time

import cv2
import numpy as np

W, H = 480, 270
SCENARIO = """<scenario format="1" name="composite-example">
  <sampling samples="1" seed="7" sequence="sobol-owen"/>
  <image width="%d" height="%d" spp="128" max_bounces="6"/>
  <environment ids="city"/>
  <ground mode="catcher" size="60"/>
  <camera><azimuth><fixed value="215"/></azimuth><elevation><fixed value="14"/></elevation>
    <distance><fixed value="9"/></distance>
    <intrinsics fx="420" fy="420" cx="240" cy="150"/></camera>
  <object name="car"><model ids="car"/><yaw><fixed value="20"/></yaw><material slot="*"/></object>
</scenario>
"""


def sh(args):
    subprocess.run(args, check=True, capture_output=True, text=True)


def render(cli, db, text, d, extra=()):
    shutil.rmtree(d, ignore_errors=True)
    os.makedirs(d)
    path = os.path.join(d, "scene_00000000.xml")
    with open(path, "w", encoding="utf-8") as f:
        f.write(text)
    t0 = time.monotonic()
    sh([cli, "render", path, "--db", db, "--out", os.path.join(d, "out"), "--quiet",
        "--threads", "1"] + list(extra))
    return time.monotonic() - t0, os.path.join(d, "out")


def channels(path, names):
    tmp = path + ".plain.exr"
    spec = ",".join("%s=%s" % (k, v) for k, v in zip("RGBA", names))
    sh(["oiiotool", path, "--ch", spec, "-d", "float", "-o", tmp])
    img = cv2.imread(tmp, cv2.IMREAD_UNCHANGED)
    os.remove(tmp)
    return img.astype(np.float64)   # BGR(A) order


def main():
    cli, src, work = sys.argv[1], sys.argv[2], os.path.abspath(sys.argv[3])
    pictures = sys.argv[sys.argv.index("--pictures") + 1] if "--pictures" in sys.argv else None
    os.environ.setdefault("OPENCV_IO_ENABLE_OPENEXR", "1")
    db = os.path.join(work, "db")
    shutil.rmtree(work, ignore_errors=True)
    shutil.copytree(os.path.join(src, "materials_db"), db)
    os.makedirs(os.path.join(db, "backgrounds"))
    scenario = os.path.join(work, "example.xml")
    with open(scenario, "w", encoding="utf-8") as f:
        f.write(SCENARIO % (W, H))
    sh([cli, "sample", scenario, "--db", db, "--out", os.path.join(work, "s"), "--quiet"])
    with open(os.path.join(work, "s", "scene_00000000.xml"), encoding="utf-8") as f:
        base = f.read()
    photo_text = re.sub(r"\s*<ground [^>]*/>", "", re.sub(r"\s*<object .*?</object>", "", base,
                                                           flags=re.S))
    _, photo = render(cli, db, photo_text, os.path.join(work, "photo"))
    rgb = channels(os.path.join(photo, "scene_00000000.exr"),
                   ["ViewLayer.Combined.R", "ViewLayer.Combined.G", "ViewLayer.Combined.B"])
    cv2.imwrite(os.path.join(db, "backgrounds", "city_view.exr"), rgb.astype(np.float32))
    t_full, full = render(cli, db, base, os.path.join(work, "full"))
    bg = ('<background id="city_view" image="backgrounds/city_view.exr" width="%d" height="%d"/>'
          % (W, H))
    comp_text = re.sub(r"(<ground [^>]*/>)", r"\1\n  " + bg, base, count=1)
    t_comp, comp = render(cli, db, comp_text, os.path.join(work, "comp"))
    c = channels(os.path.join(comp, "scene_00000000_composite.exr"),
                 ["ViewLayer.Composite.R", "ViewLayer.Composite.G", "ViewLayer.Composite.B"])
    f = channels(os.path.join(full, "scene_00000000.exr"),
                 ["ViewLayer.Combined.R", "ViewLayer.Combined.G", "ViewLayer.Combined.B",
                  "ViewLayer.Combined.A"])
    s = channels(os.path.join(comp, "scene_00000000_composite.exr"),
                 ["ViewLayer.Shadow.R", "ViewLayer.Shadow.G", "ViewLayer.Shadow.B"])
    region = (f[:, :, 3] > 0) | (np.abs(s - 1).max(axis=2) > 0.02)
    m = np.abs(c - f[:, :, :3])[region].mean() / np.abs(f[:, :, :3])[region].mean()
    print("image %dx%d, 128 spp, 1 thread" % (W, H))
    print("full render (HDRI + catcher):        %.2f s" % t_full)
    print("render + composite (<background>):   %.2f s  (compositing +%.2f s, %.1f %%)"
          % (t_comp, t_comp - t_full, 100 * (t_comp - t_full) / t_full))
    print("composite vs full render: rel_mad %.5f on %d pixels" % (m, region.sum()))
    # the compositing's own cost: both scenes at 1 sample per pixel (path
    # tracing then costs little), the best of 3
    cost = []
    for text, name in ((base, "full1"), (comp_text, "comp1")):
        cost.append(min(render(cli, db, text, os.path.join(work, name), ["--spp", "1"])[0]
                        for _ in range(3)))
    print("at 1 spp (best of 3): full %.3f s, with <background> %.3f s: compositing and its "
          "outputs +%.3f s per %dx%d frame" % (cost[0], cost[1], cost[1] - cost[0], W, H))
    if pictures:
        shutil.copy(os.path.join(photo, "scene_00000000.png"),
                    os.path.join(pictures, "compositing-photo.png"))
        shutil.copy(os.path.join(full, "scene_00000000.png"),
                    os.path.join(pictures, "compositing-render.png"))
        shutil.copy(os.path.join(comp, "scene_00000000.png"),
                    os.path.join(pictures, "compositing-composite.png"))
        grey = np.clip(s.mean(axis=2), 0, 1.2) / 1.2
        cv2.imwrite(os.path.join(pictures, "compositing-shadow.png"),
                    np.round(grey * 255).astype(np.uint8))


if __name__ == "__main__":
    main()
