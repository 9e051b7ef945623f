#!/usr/bin/env python3
"""`synthpipe post`: re-processing rendered frames from their EXRs (docs/post.md).

    test_post_cmd.py SYNTHPIPE SOURCE_DIR WORK_DIR

Samples a scenario in four variants (lens + chromatic aberration + blur +
noise + JPEG; a pinhole without any <post>; photometric effects with a tone
curve; the lens alone), renders each one directly, then re-processes the
renders of one variant with the scene descriptions of another and checks
that every file `synthpipe post` writes is byte-identical to the direct
render's (picture, id PNGs, JSON, _post.exr, the copied EXR, COCO) and that
it writes no other file; the overscanned EXRs of the lens variants serve the
pinhole ones (the same picture and labels, the JSON recording the overscan),
an EXR without overscan is refused for a lens.  Also: the sample count of `render --spp` is kept,
and bad input is refused with exit 2 and a message naming the file: a scene
that differs in more than its <post>, a missing EXR, an EXR not written by
synthpipe, --out equal to --in.
Prints what it checked; exit 0 when every check holds.
"""
import json
import os
import shutil
import subprocess
import sys

import numpy as np
import OpenImageIO as oiio

CLI, SRC, WORK = sys.argv[1], sys.argv[2], sys.argv[3]
DB = os.path.join(SRC, "materials_db")

SCENARIO = """<?xml version="1.0" encoding="UTF-8"?>
<scenario format="1" name="post-cmd">
  <sampling samples="3" seed="11" sequence="sobol"/>
  <image width="96" height="72" spp="8"/>
  <camera><distance><fixed value="2.6"/></distance>
    <azimuth><uniform min="0" max="360"/></azimuth></camera>
  <object name="a"><model classes="crate ball"/><material slot="*"/>
    <x><uniform min="-1.2" max="1.2"/></x></object>
  <object name="b"><model classes="crate ball"/><material slot="*"/>
    <y><uniform min="-1.2" max="1.2"/></y></object>
  <environment/>
  <post name="lens" type="distortion" model="brown">
    <k1><uniform min="-0.5" max="-0.3"/></k1><k2><fixed value="0.05"/></k2></post>
  <post name="ca" type="chromatic-aberration">
    <red-scale><fixed value="1.006"/></red-scale></post>
  <post name="soft" type="blur"><sigma><fixed value="0.8"/></sigma></post>
  <post name="sensor" type="noise"><iso><loguniform min="200" max="3200"/></iso></post>
  <post name="curve" type="tone" curve="gamma"><gamma><fixed value="2.2"/></gamma></post>
  <post name="jpg" type="jpeg"><quality><uniform min="60" max="90"/></quality></post>
  <variant name="pinhole"><disable post="lens"/><disable post="ca"/><disable post="soft"/>
    <disable post="sensor"/><disable post="curve"/><disable post="jpg"/></variant>
  <variant name="photometric"><disable post="lens"/><disable post="ca"/>
    <disable post="jpg"/></variant>
  <variant name="lens"><disable post="soft"/><disable post="sensor"/>
    <disable post="curve"/><disable post="jpg"/></variant>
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


def files(d):
    return sorted(n for n in os.listdir(d) if not n.startswith("."))   # not the lock


def same_files(a, b):
    """Names of the files that differ (or exist in one folder only)."""
    fa, fb = files(a), files(b)
    diff = sorted(set(fa) ^ set(fb))
    for n in sorted(set(fa) & set(fb)):
        if open(os.path.join(a, n), "rb").read() != open(os.path.join(b, n), "rb").read():
            diff.append(n)
    return diff


def main():
    if os.path.isdir(WORK):
        shutil.rmtree(WORK)
    os.makedirs(WORK)
    scn = os.path.join(WORK, "post.xml")
    with open(scn, "w") as f:
        f.write(SCENARIO)
    variants = (None, "pinhole", "photometric", "lens")
    scenes, renders = {}, {}
    for v in variants:
        tag = v or "base"
        sdir = os.path.join(WORK, "scenes-" + tag)
        run("sample", scn, "--db", DB, "--out", sdir, *(["--variant", v] if v else []))
        scenes[tag] = sdir
        renders[tag] = os.path.join(WORK, "render-" + tag)
        # --spp below the scenes' 8: the sample count comes from the EXR
        run("render", sdir, "--db", DB, "--out", renders[tag], "--spp", "3", "--quiet")
    check(any(n.endswith("_post.exr") for n in files(renders["base"])) and
          any(n.endswith(".jpg") for n in files(renders["base"])) and
          not any(n.endswith("_post.exr") for n in files(renders["photometric"])),
          "the direct renders: _post.exr and JPEG with the lens variant, none without")

    # every pair: the frames of one variant through the <post> of another.  The
    # lens variants render with an overscan (docs/post.md#overscan): their
    # EXRs serve the pinhole variants too (the picture and labels are then
    # byte-identical to a direct render; the EXR is the one re-processed and
    # the JSON records its overscan), but an EXR without overscan cannot
    # serve a lens: refused.
    lens = {"base", "lens"}
    for src in ("base", "pinhole", "photometric", "lens"):
        for dst in ("base", "pinhole", "photometric", "lens"):
            if src == dst and src != "pinhole":
                continue
            out = os.path.join(WORK, "post-%s-to-%s" % (src, dst))
            args = ["post", scenes[dst], "--in", renders[src], "--out", out, "--db", DB,
                    "--quiet"]
            if dst in lens and src not in lens:
                r = subprocess.run([CLI] + args, capture_output=True, text=True)
                check(r.returncode == 2 and "less than this scene's lens needs" in r.stderr and
                      "render the scene again" in r.stderr,
                      "post of the %s render with the %s scenes: refused, the EXR has no "
                      "overscan (exit %d: %s)" % (src, dst, r.returncode,
                                                 r.stderr.strip().splitlines()[:1]))
                continue
            run(*args)
            diff = same_files(renders[dst], out)
            if src in lens and dst not in lens:
                # the EXR is the overscanned one re-processed; the JSON says so
                exr_same = all(open(os.path.join(out, n), "rb").read() ==
                               open(os.path.join(renders[src], n), "rb").read()
                               for n in files(out) if n.endswith(".exr"))
                json_same = True
                for n in files(out):
                    if not n.startswith("scene_") or not n.endswith(".json"):
                        continue
                    a = json.load(open(os.path.join(out, n)))
                    b = json.load(open(os.path.join(renders[dst], n)))
                    o = a["image"].pop("overscan", None)
                    json_same &= a == b and o is not None and o["needed"] == [0, 0, 0, 0] \
                        and o["left"] > 0
                diff = [n for n in diff if not n.endswith(".exr") and not n.endswith(".json")]
                check(not diff and exr_same and json_same,
                      "post of the %s render with the %s scenes: the same picture, ids and "
                      "COCO as the direct render byte for byte, the EXR the overscanned one, "
                      "the JSON the same but for its overscan (%d files%s)"
                      % (src, dst, len(files(out)),
                         ", differing: " + " ".join(diff) if diff else ""))
                continue
            check(not diff, "post of the %s render with the %s scenes: the same files as the "
                  "direct render, byte for byte (%d files%s)"
                  % (src, dst, len(files(out)), ", differing: " + " ".join(diff) if diff else ""))

    # bad input: exit 2, a message naming the file
    base0 = os.path.join(scenes["base"], "scene_00000000.xml")
    text = open(base0).read()
    moved = os.path.join(WORK, "moved", "scene_00000000.xml")
    os.makedirs(os.path.dirname(moved))
    with open(moved, "w") as f:
        f.write(text.replace(
            "<transform>1 0 0", "<transform>1.0001 0 0", 1))
    check(open(moved).read() != text, "(test setup: an object's transform changed)")

    def refused(args, want, what):
        r = subprocess.run([CLI, "post"] + args, capture_output=True, text=True)
        check(r.returncode == 2 and want in r.stderr,
              "%s: exit 2 and '%s' (got %d: %s)" % (what, want, r.returncode, r.stderr.strip()))

    refused([moved, "--in", renders["base"], "--out", os.path.join(WORK, "bad1"), "--db", DB],
            "%s: the EXR %s was rendered from another scene" %
            (moved, os.path.join(renders["base"], "scene_00000000.exr")),
            "a scene that differs in more than its <post>")
    empty = os.path.join(WORK, "empty")
    os.makedirs(empty)
    refused([base0, "--in", empty, "--out", os.path.join(WORK, "bad2"), "--db", DB],
            "%s: no such rendered EXR" % os.path.join(empty, "scene_00000000.exr"),
            "a render folder without the scene's EXR")
    foreign = os.path.join(WORK, "foreign")
    os.makedirs(foreign)
    src = oiio.ImageInput.open(os.path.join(renders["base"], "scene_00000000.exr"))
    spec = src.spec()
    names = list(spec.channelnames)
    pixels = src.read_image(0, spec.nchannels, "float")
    src.close()
    ospec = oiio.ImageSpec(spec.width, spec.height, spec.nchannels, "float")
    ospec.channelnames = tuple(names)
    out = oiio.ImageOutput.create(os.path.join(foreign, "scene_00000000.exr"))
    out.open(os.path.join(foreign, "scene_00000000.exr"), ospec)
    out.write_image(np.asarray(pixels, dtype=np.float32))
    out.close()
    refused([base0, "--in", foreign, "--out", os.path.join(WORK, "bad3"), "--db", DB],
            "not an EXR of `synthpipe render`", "an EXR without synthpipe's attributes")
    refused([base0, "--in", renders["base"], "--out", renders["base"], "--db", DB],
            "--out must be another folder than --in", "--out equal to --in")
    check(not os.path.exists(os.path.join(WORK, "bad1", "scene_00000000.json")) and
          not os.path.exists(os.path.join(WORK, "bad3", "scene_00000000.json")),
          "nothing written for the refused scenes")

    print("%d passed, %d failed" % (passed[0], len(failures)))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
