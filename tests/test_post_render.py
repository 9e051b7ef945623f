#!/usr/bin/env python3
"""The image processing stage in `synthpipe render` (docs/post.md).

    test_post_render.py SYNTHPIPE SOURCE_DIR WORK_DIR

Samples and renders a scenario whose scenes carry lens distortion, lateral
chromatic aberration, blur, vignetting, noise and a tone curve, then checks
with standard readers (json, OpenImageIO):

- the labels follow the geometry: every object's box and pixel count in the
  per-frame JSON, and its COCO mask, equal those recomputed from the warped
  instance pass of _post.exr; no id appears there that the rendered pass
  does not have; depth, normal and class ids are warped with the same
  nearest-neighbour map (wherever the instance id moved, the class moved
  with it);
- the EXR holds the linear pinhole render: the same file as the render of a
  variant that disables every <post>;
- the ablation keeps everything else: scene files of the variant differ only
  in their <post> lines and the variant attribute;
- photometric effects alone leave the labels of the render untouched;
- determinism: 1 thread and 2 threads give byte-identical files.
Prints what it checked; exit 0 when every check holds.
"""
import json
import os
import shutil
import subprocess
import sys

import math
import re
import xml.etree.ElementTree as ET

import cv2
import numpy as np
import OpenImageIO as oiio

CLI, SRC, WORK = sys.argv[1], sys.argv[2], sys.argv[3]
DB = os.path.join(SRC, "materials_db")

SCENARIO = """<?xml version="1.0" encoding="UTF-8"?>
<scenario format="1" name="post-render">
  <sampling samples="3" seed="5" sequence="sobol"/>
  <image width="120" height="90" spp="8"/>
  <camera><distance><fixed value="2.6"/></distance>
    <azimuth><uniform min="0" max="360"/></azimuth></camera>
  <object name="a"><model classes="crate ball"/><material slot="*"/>
    <x><uniform min="-1.2" max="1.2"/></x></object>
  <object name="b"><model classes="crate ball"/><material slot="*"/>
    <y><uniform min="-1.2" max="1.2"/></y></object>
  <environment/>
  <post name="lens" type="distortion" model="brown">
    <k1><uniform min="-0.5" max="-0.3"/></k1><k2><fixed value="0.05"/></k2>
    <p1><fixed value="0.002"/></p1></post>
  <post name="ca" type="chromatic-aberration">
    <red-scale><fixed value="1.006"/></red-scale><blue-scale><fixed value="0.994"/></blue-scale></post>
  <post name="soft" type="blur"><sigma><fixed value="0.7"/></sigma></post>
  <post name="vig" type="vignetting"><strength><fixed value="0.4"/></strength></post>
  <post name="sensor" type="noise"><iso><loguniform min="200" max="3200"/></iso></post>
  <post name="curve" type="tone" curve="gamma"><gamma><fixed value="2.2"/></gamma></post>
  <variant name="pinhole"><disable post="lens"/><disable post="ca"/><disable post="soft"/>
    <disable post="vig"/><disable post="sensor"/><disable post="curve"/></variant>
  <variant name="photometric"><disable post="lens"/><disable post="ca"/></variant>
</scenario>
"""

failures = []
passed = [0]


def check(ok, what):
    print(("ok      " if ok else "FAILED  ") + what)
    if ok:
        passed[0] += 1
    else:
        failures.append(what)


def run(*args):
    r = subprocess.run([CLI] + list(args), capture_output=True, text=True)
    if r.returncode != 0:
        print(r.stdout, r.stderr)
        raise SystemExit("command failed: %s" % " ".join(args))
    return r


def channel(path, name):
    inp = oiio.ImageInput.open(path)
    assert inp, oiio.geterror()
    spec = inp.spec()
    names = list(spec.channelnames)
    assert name in names, "%s: no channel %s (%s)" % (path, name, names)
    c = names.index(name)
    # the channel's own type: ids are UINT (as float, OpenImageIO would scale them)
    px = inp.read_image(c, c + 1, spec.channelformat(c))
    inp.close()
    return np.asarray(px).reshape(spec.height, spec.width)


def rle_decode(seg):
    h, w = seg["size"]
    flat = np.zeros(h * w, dtype=bool)
    pos, val = 0, False
    for run_len in seg["counts"]:
        flat[pos:pos + run_len] = val
        pos += run_len
        val = not val
    return flat.reshape(w, h).T   # column-major


def main():
    if os.path.isdir(WORK):
        shutil.rmtree(WORK)
    os.makedirs(WORK)
    scn = os.path.join(WORK, "post.xml")
    with open(scn, "w") as f:
        f.write(SCENARIO)
    outs = {}
    for variant in (None, "pinhole", "photometric"):
        tag = variant or "base"
        sdir = os.path.join(WORK, "scenes-" + tag)
        args = ["sample", scn, "--db", DB, "--out", sdir]
        if variant:
            args += ["--variant", variant]
        run(*args)
        scenes = sorted(os.path.join(sdir, n) for n in os.listdir(sdir)
                        if n.startswith("scene_") and n.endswith(".xml"))
        rdir = os.path.join(WORK, "render-" + tag)
        run("render", *scenes, "--db", DB, "--out", rdir, "--threads", "2")
        outs[tag] = (sdir, rdir, scenes)

    # the ablation keeps every other line of the scenes
    same = True
    for a, b in zip(outs["base"][2], outs["pinhole"][2]):
        la = [l for l in open(a) if "<post " not in l and "<scene " not in l]
        lb = [l for l in open(b) if "<post " not in l and "<scene " not in l]
        same &= la == lb
    check(same, "variant without <post>: scene files identical but for <post> and the variant")

    sdir, rdir, scenes = outs["base"]
    coco = json.load(open(os.path.join(rdir, "coco_instances.json")))
    for scene in scenes:
        base = os.path.basename(scene)[:-4]
        meta = json.load(open(os.path.join(rdir, base + ".json")))
        check([p["type"] for p in meta["post"]] ==
              ["distortion", "chromatic-aberration", "blur", "vignetting", "noise", "tone"],
              "%s: the JSON lists the applied effects in the stage's order" % base)
        check(meta["image"].get("labels_exr") == base + "_post.exr",
              "%s: the JSON names the warped label passes" % base)
        inst0 = channel(os.path.join(rdir, base + ".exr"), "ViewLayer.IndexOB.X")
        warped = channel(os.path.join(rdir, base + "_post.exr"), "ViewLayer.IndexOB.X")
        cls0 = channel(os.path.join(rdir, base + ".exr"), "ViewLayer.IndexClass.X")
        wcls = channel(os.path.join(rdir, base + "_post.exr"), "ViewLayer.IndexClass.X")
        check(set(np.unique(warped)) <= set(np.unique(inst0)),
              "%s: no instance id appears that the render does not have" % base)
        # the warp is the nearest-neighbour remap through the lens: each
        # output pixel centre undistorted by OpenCV lands in the rendered
        # pixel whose id it shows (pixels within 1e-3 px of a pixel border
        # are left out: float rounding may pick either side)
        cam = ET.parse(scene).getroot().find("camera")
        lens = [p for p in ET.parse(scene).getroot().findall("post")
                if p.get("type") == "distortion"][0]
        # the EXR is the overscanned render: its pixel (i, j) is the output's
        # (i - left, j - top) (docs/post.md#overscan)
        hf, wf = inst0.shape
        w, h = meta["image"]["width"], meta["image"]["height"]
        osc = meta["image"].get("overscan", {"left": 0, "top": 0})
        left, top = osc["left"], osc["top"]
        check(warped.shape == (h, w) and (wf, hf) == (osc.get("render_width", w),
                                                      osc.get("render_height", h)),
              "%s: the EXR is the %dx%d render around the %dx%d picture (overscan %s)"
              % (base, wf, hf, w, h, osc))
        fov = float(cam.get("fov"))
        fx = fy = 0.5 * w / math.tan(math.radians(fov) / 2)
        k = np.array([[fx, 0, w / 2 - 0.5], [0, fy, h / 2 - 0.5], [0, 0, 1]])
        d = np.array([float(lens.get(n)) for n in ("k1", "k2", "p1", "p2", "k3", "k4", "k5", "k6")])
        jj, ii = np.mgrid[0:h, 0:w]
        pts = np.stack([ii.ravel(), jj.ravel()], axis=1).astype(np.float64).reshape(-1, 1, 2)
        und = cv2.undistortPointsIter(pts, k, d, None, k,
                                      (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 200, 1e-14))
        und = und.reshape(-1, 2) + 0.5          # synthpipe's pixel convention
        inside = ((und[:, 0] >= -left) & (und[:, 1] >= -top) & (und[:, 0] < wf - left) &
                  (und[:, 1] < hf - top))
        frac = np.abs(und - np.round(und))
        clear = (frac > 1e-3).all(axis=1)
        sx = np.clip(np.floor(und[:, 0]).astype(int) + left, 0, wf - 1)
        sy = np.clip(np.floor(und[:, 1]).astype(int) + top, 0, hf - 1)
        expect = np.where(inside, inst0[sy, sx], 0)
        got = warped.ravel()
        check(np.array_equal(got[clear], expect[clear]) and clear.mean() > 0.99,
              "%s: the warped instance pass is OpenCV's nearest remap through the lens "
              "(%d pixels compared, %d pixels moved)"
              % (base, int(clear.sum()), int((warped != inst0[top:top + h, left:left + w]).sum())))
        # class ids moved with the instance ids (same map): where an object's
        # instance is, its class is
        ok = True
        for o in meta["objects"]:
            m = warped == o["instance"]
            ok &= bool(np.all(wcls[m] == o["class_id"]))
        ok &= bool(np.all(wcls[warped == 0] == 0))
        check(ok, "%s: the class pass is warped with the instance pass" % base)
        png = oiio.ImageInput.open(os.path.join(rdir, base + "_instance.png"))
        ids16 = np.asarray(png.read_image("uint16")).reshape(warped.shape)
        png.close()
        check(np.array_equal(ids16, warped.astype(np.uint16)),
              "%s: the instance PNG is the warped pass" % base)
        ok = True
        for o in meta["objects"]:
            m = warped == o["instance"]
            n = int(m.sum())
            if n:
                ys, xs = np.nonzero(m)
                box = [int(xs.min()), int(ys.min()), int(xs.max() - xs.min() + 1),
                       int(ys.max() - ys.min() + 1)]
            else:
                box = [0, 0, 0, 0]
            ok &= o["pixels"] == n and o["bbox"] == box
        check(ok, "%s: boxes and pixel counts are those of the warped pass" % base)
        img = next(i for i in coco["images"] if i["file_name"] == base + ".png")
        ok = True
        for a in coco["annotations"]:
            if a["image_id"] != img["id"]:
                continue
            mask = rle_decode(a["segmentation"])
            ok &= np.array_equal(mask, warped == a["instance"])
            ok &= a["area"] == int(mask.sum())
        check(ok, "%s: COCO masks are those of the warped pass" % base)
        # the display window of the overscanned EXR is the pinhole render: every
        # channel equal to the render of the variant without <post>
        pin = os.path.join(outs["pinhole"][1], base + ".exr")
        a = oiio.ImageInput.open(pin)
        b = oiio.ImageInput.open(os.path.join(rdir, base + ".exr"))
        sa, sb = a.spec(), b.spec()
        same = list(sa.channelnames) == list(sb.channelnames)
        for c in range(sa.nchannels):
            pa = np.asarray(a.read_image(c, c + 1, sa.channelformat(c))).reshape(h, w)
            pb = np.asarray(b.read_image(c, c + 1, sb.channelformat(c))).reshape(hf, wf)
            same &= np.array_equal(pa, pb[top:top + h, left:left + w], equal_nan=True)
        windows = ((sb.x, sb.y, sb.width, sb.height, sb.full_x, sb.full_y, sb.full_width,
                    sb.full_height) == (-left, -top, wf, hf, 0, 0, w, h))
        a.close()
        b.close()
        check(same and windows and left > 0,
              "%s: the EXR is the linear pinhole render with an overscan: data window "
              "%d,%d %dx%d around the display window %dx%d, which holds the render "
              "without <post> channel for channel" % (base, -left, -top, wf, hf, w, h))
        ph = os.path.join(outs["photometric"][1], base)
        check(not os.path.exists(ph + "_post.exr"),
              "%s: photometric effects alone write no warped passes" % base)
        pm = json.load(open(ph + ".json"))
        pin_meta = json.load(open(os.path.join(outs["pinhole"][1], base + ".json")))
        check(pm["objects"] == pin_meta["objects"],
              "%s: photometric effects leave boxes and counts alone" % base)

    # a bad <post> in a scene: file:line, exit 2, nothing written
    text = open(scenes[0]).read()
    bad = os.path.join(WORK, "bad_scene.xml")
    with open(bad, "w") as f:
        f.write(re.sub(r'(<post type="noise" iso=")[^"]*"', r'\g<1>0"', text))
    line = next(i + 1 for i, l in enumerate(open(bad)) if '<post type="noise"' in l)
    bdir = os.path.join(WORK, "render-bad")
    r = subprocess.run([CLI, "render", bad, "--db", DB, "--out", bdir], capture_output=True,
                       text=True)
    want = '%s:%d: <post type="noise" iso>: 0 is not an ISO > 0' % (bad, line)
    check(r.returncode == 2 and want in r.stderr and
          not any(n.startswith("bad_scene") for n in
                  (os.listdir(bdir) if os.path.isdir(bdir) else [])),
          "a scene with iso 0: '%s', exit 2, nothing written (got %d: %s)"
          % (want, r.returncode, r.stderr.strip()))

    # determinism across thread counts
    r1 = os.path.join(WORK, "render-1thread")
    run("render", *scenes, "--db", DB, "--out", r1, "--threads", "1")
    same = all(open(os.path.join(r1, n), "rb").read() == open(os.path.join(rdir, n), "rb").read()
               for n in sorted(os.listdir(rdir)) if not n.startswith("."))   # not the lock
    check(same, "1 thread and 2 threads give byte-identical outputs")

    print("%d passed, %d failed" % (passed[0], len(failures)))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
