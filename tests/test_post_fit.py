#!/usr/bin/env python3
"""`synthpipe post-fit`: the sensor parameters recovered from images made with
known ones (docs/post.md, "Matching a real dataset").

    test_post_fit.py SYNTHPIPE POST_TOOL SOURCE_DIR WORK_DIR

Charts of flat patches and slanted edges (post_tool chart) go through the
image processing stage itself (sp__post_apply: blur, shot + read noise, the
sRGB tone curve) and are written as PNG, or as JPEG by OpenImageIO's libjpeg
at a known quality; JPEGs are also written by OpenCV (cv2.imwrite, its own
libjpeg) and by `synthpipe post` re-processing a render with a <post
type="jpeg">.  `synthpipe post-fit` must recover, within 10 %:
- the noise: E (electrons per unit value, so the ISO at the default full
  well) at ISO 200, 800, 3200; the read noise where it matters (ISO 1600
  with 20 electrons, ISO 3200 with 3); the noise measured per level against
  the model's standard deviation sqrt(x / E + (r / E)^2);
- the blur sigma at 0.8, 1.5 and 3 pixels, also under noise;
- the JPEG quality, exactly, from every writer; none for a PNG.
The printed <post> block must be a valid part of a scenario (synthpipe check).
Bad input: a missing file, a file that is not an image: exit 2, the file named.
Prints what it checked; exit 0 when every check holds.
"""
import math
import os
import re
import shutil
import subprocess
import sys

import cv2
import numpy as np

CLI, TOOL, SRC, WORK = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4]
DB = os.path.join(SRC, "materials_db")
W, H = 480, 360

failures = []
passed = [0]


def check(ok, what):
    print(("ok      " if ok else "FAILED  ") + what)
    if ok:
        passed[0] += 1
    else:
        failures.append(what)


def run(*args):
    r = subprocess.run(list(args), capture_output=True, text=True)
    if r.returncode != 0:
        print(r.stdout, r.stderr)
        raise SystemExit("command failed: %s" % " ".join(args))
    return r


def chart(name, iso=0, read=0, sigma=0, quality=0, seed=1):
    path = os.path.join(WORK, name)
    run(TOOL, "chart", path, str(W), str(H), str(iso), str(read), str(sigma), str(quality),
        str(seed))
    return path


def fit(*paths):
    """The figures of post-fit's comments and the per-level table."""
    r = run(CLI, "post-fit", "--levels", *paths)
    out, res = r.stdout, {"xml": r.stdout}
    m = re.search(r"E = ([0-9.e+]+) electrons per unit, read noise r = ([0-9.e+-]+) electrons:"
                  r" ISO ([0-9.e+]+)", out)
    if m:
        res["E"], res["read"], res["iso"] = (float(g) for g in m.groups())
    m = re.search(r"Gaussian sigma ([0-9.e+-]+) px", out)
    if m:
        res["sigma"] = float(m.group(1))
    m = re.search(r"quality ([0-9]+) \(", out)
    if m:
        res["quality"] = int(m.group(1))
    res["levels"] = [tuple(float(x) for x in l.split()[1:4])
                     for l in r.stderr.splitlines() if l and l[0].isdigit()]
    return res


def near(got, want, tol=0.10):
    return got is not None and abs(got - want) <= tol * abs(want)


def main():
    if os.path.isdir(WORK):
        shutil.rmtree(WORK)
    os.makedirs(WORK)

    # noise: E = full-well * 100 / iso at the default full well of 10000
    for iso, read in ((200, 3), (800, 3), (3200, 3), (1600, 20)):
        r = fit(chart("noise-%d-%d.png" % (iso, read), iso=iso, read=read, seed=iso))
        want_e = 10000 * 100 / iso
        check(near(r.get("E"), want_e) and near(r.get("iso"), iso),
              "noise ISO %d read %d: E %.4g (want %.4g), ISO %.4g"
              % (iso, read, r.get("E", float("nan")), want_e, r.get("iso", float("nan"))))
        if (iso, read) in ((1600, 20), (3200, 3)):
            check(near(r.get("read"), read),
                  "noise ISO %d: read noise %.3g electrons (want %d)"
                  % (iso, r.get("read", float("nan")), read))
        worst = max(abs(math.sqrt(x / want_e + (read / want_e) ** 2) - sd) /
                    math.sqrt(x / want_e + (read / want_e) ** 2)
                    for x, sd, n in r["levels"])
        check(len(r["levels"]) >= 10 and worst <= 0.10,
              "noise ISO %d read %d: %d levels, each standard deviation within %.1f %% of the "
              "model's" % (iso, read, len(r["levels"]), 100 * worst))

    # blur
    for sigma, iso in ((0.8, 0), (1.5, 0), (3.0, 0), (1.5, 400)):
        r = fit(chart("blur-%g-%d.png" % (sigma, iso), iso=iso, read=3, sigma=sigma))
        check(near(r.get("sigma"), sigma),
              "blur sigma %g%s: %.3g px" % (sigma, " under noise (ISO %d)" % iso if iso else "",
                                            r.get("sigma", float("nan"))))
    r = fit(chart("sharp.png"))
    check(r.get("sigma", 1) < 0.2, "a sharp chart: sigma %.3g px" % r.get("sigma", float("nan")))

    # JPEG quality: OpenImageIO's libjpeg (the stage's writer), OpenCV, synthpipe post
    png = chart("for-jpeg.png", iso=400, read=3, sigma=1)
    for q in (30, 60, 75, 90, 97):
        r = fit(chart("q%d.jpg" % q, iso=400, read=3, sigma=1, quality=q))
        check(r.get("quality") == q, "JPEG quality %d (OpenImageIO): %s" % (q, r.get("quality")))
    img = cv2.imread(png)
    for q in (45, 85):
        p = os.path.join(WORK, "cv%d.jpg" % q)
        cv2.imwrite(p, img, [cv2.IMWRITE_JPEG_QUALITY, q])
        r = fit(p)
        check(r.get("quality") == q, "JPEG quality %d (OpenCV): %s" % (q, r.get("quality")))
    check("quality" not in fit(png), "a PNG: no JPEG quality")
    r = fit(os.path.join(WORK, "q60.jpg"), os.path.join(WORK, "q75.jpg"),
            os.path.join(WORK, "q90.jpg"))
    check(r.get("quality") == 75 and re.search(r'<quality><uniform min="(\d+)" max="(\d+)"/>',
                                               r["xml"]).groups() == ("60", "90"),
          "three JPEGs: the median quality 75, the distribution over 60..90")

    scenario = os.path.join(WORK, "fit.xml")
    with open(scenario, "w") as f:
        f.write('<?xml version="1.0"?>\n<scenario format="1" name="fit">\n'
                '  <sampling samples="2"/>\n  <image width="64" height="48" spp="4"/>\n'
                '  <object name="a"><model classes="crate ball"/><material slot="*"/></object>\n'
                '  <environment/>\n' +
                fit(chart("all.jpg", iso=800, read=3, sigma=1.5, quality=90))["xml"] +
                '  <variant name="jpg75"><disable post="sensor"/><disable post="soft"/>'
                '</variant>\n</scenario>\n')
    c = subprocess.run([CLI, "check", "--db", DB, "--scenario", scenario], capture_output=True,
                       text=True)
    check(c.returncode == 0 and open(scenario).read().count("<post ") == 3,
          "the printed <post> block (noise, blur, JPEG) is a valid part of a scenario (%s)"
          % (c.stdout + c.stderr).strip().splitlines()[-1])

    # the JPEG quality of frames re-processed by `synthpipe post`
    clean = os.path.join(WORK, "scenes-clean")
    run(CLI, "sample", scenario, "--db", DB, "--out", clean, "--variant", "jpg75", "--quiet")
    # a render without any image processing, then post with the scenario's JPEG
    plain = os.path.join(WORK, "plain.xml")
    with open(plain, "w") as f:
        f.write(re.sub(r"<post .*?</post>\n|<!--.*?-->\n|<variant .*?</variant>\n", "",
                       open(scenario).read(), flags=re.S))
    pscenes = os.path.join(WORK, "scenes-plain")
    run(CLI, "sample", plain, "--db", DB, "--out", pscenes, "--quiet")
    render = os.path.join(WORK, "render")
    run(CLI, "render", pscenes, "--db", DB, "--out", render, "--quiet")
    post = os.path.join(WORK, "post")
    run(CLI, "post", clean, "--in", render, "--out", post, "--db", DB, "--quiet")
    jpgs = sorted(os.path.join(post, n) for n in os.listdir(post) if n.endswith(".jpg"))
    qs = [fit(p).get("quality") for p in jpgs]
    want = [int(0.5 + float(re.search(r'<post type="jpeg" quality="([0-9.e+-]+)"',
                                  open(os.path.join(clean, "scene_%08d.xml" % i)).read())
                        .group(1))) for i in range(len(jpgs))]
    check(len(jpgs) == 2 and qs == want,
          "frames re-encoded by synthpipe post: qualities %s recovered (%s)" % (want, qs))

    # bad input
    r = subprocess.run([CLI, "post-fit", os.path.join(WORK, "missing.png")], capture_output=True,
                       text=True)
    check(r.returncode == 2 and os.path.join(WORK, "missing.png") + ":" in r.stderr,
          "a missing file: exit 2, the file named (%s)" % r.stderr.strip())
    text = os.path.join(WORK, "text.png")
    with open(text, "w") as f:
        f.write("not an image\n")
    r = subprocess.run([CLI, "post-fit", png, text], capture_output=True, text=True)
    check(r.returncode == 2 and text + ":" in r.stderr and not r.stdout,
          "a file that is not an image: exit 2, the file named, nothing printed (%s)"
          % r.stderr.strip())

    print("%d passed, %d failed" % (passed[0], len(failures)))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
