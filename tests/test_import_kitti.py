#!/usr/bin/env python3
"""synthpipe import-kitti (docs/cli.md) on a small KITTI-like folder.

usage: test_import_kitti.py SYNTHPIPE WORK_DIR

The folder has three frames: PNGs written with OpenCV, calibrations with the
published numbers of frame 000000 of the KITTI object benchmark (training),
label files with a DontCare line.  Checked: the background XML (xml.etree)
against the calibration and image sizes, `synthpipe check` passing, that a
second import writes nothing, and that bad folders (a missing calibration, a
malformed calibration line, an unreadable image) exit 2 with every problem
as file:line and leave the database byte for byte unchanged.
"""
import hashlib
import os
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET

import cv2
import numpy as np

SP, WORK = sys.argv[1], sys.argv[2]

# training/calib/000000.txt of the KITTI object benchmark
CALIB = """P0: 7.070493000000e+02 0.000000000000e+00 6.040814000000e+02 0.000000000000e+00 0.000000000000e+00 7.070493000000e+02 1.805066000000e+02 0.000000000000e+00 0.000000000000e+00 0.000000000000e+00 1.000000000000e+00 0.000000000000e+00
P1: 7.070493000000e+02 0.000000000000e+00 6.040814000000e+02 -3.797842000000e+02 0.000000000000e+00 7.070493000000e+02 1.805066000000e+02 0.000000000000e+00 0.000000000000e+00 0.000000000000e+00 1.000000000000e+00 0.000000000000e+00
P2: 7.070493000000e+02 0.000000000000e+00 6.040814000000e+02 4.575831000000e+01 0.000000000000e+00 7.070493000000e+02 1.805066000000e+02 -3.454157000000e-01 0.000000000000e+00 0.000000000000e+00 1.000000000000e+00 4.981016000000e-03
P3: 7.070493000000e+02 0.000000000000e+00 6.040814000000e+02 -3.341081000000e+02 0.000000000000e+00 7.070493000000e+02 1.805066000000e+02 2.330660000000e+00 0.000000000000e+00 0.000000000000e+00 1.000000000000e+00 3.201153000000e-03
R0_rect: 9.999128000000e-01 1.009263000000e-02 -8.511932000000e-03 -1.012729000000e-02 9.999406000000e-01 -4.037671000000e-03 8.470675000000e-03 4.123522000000e-03 9.999556000000e-01
Tr_velo_to_cam: 6.927964000000e-03 -9.999722000000e-01 -2.757829000000e-03 -2.457729000000e-02 -1.162982000000e-03 2.749836000000e-03 -9.999955000000e-01 -6.127237000000e-02 9.999753000000e-01 6.931141000000e-03 -1.143899000000e-03 -3.321029000000e-01
Tr_imu_to_velo: 9.999976000000e-01 7.553071000000e-04 -2.035826000000e-03 -8.086759000000e-01 -7.854027000000e-04 9.998898000000e-01 -1.482298000000e-02 3.195559000000e-01 2.024406000000e-03 1.482454000000e-02 9.998881000000e-01 -7.997231000000e-01
"""

LABELS = {
    "000000": "Pedestrian 0.00 0 -0.20 712.40 143.00 810.73 307.92 1.89 0.48 1.20 1.84 1.47 8.41 0.01\n",
    "000001": "Truck 0.00 0 -1.57 599.41 156.40 629.75 189.25 2.85 2.63 12.34 0.47 1.49 69.44 -1.56\n"
              "Car 0.00 0 1.85 387.63 181.54 423.81 203.12 1.67 1.87 3.69 -16.53 2.39 58.49 1.57\n"
              "DontCare -1 -1 -10 503.89 169.71 590.61 190.13 -1 -1 -1 -1000 -1000 -1000 -10\n",
}
SIZES = {"000000": (1224, 370), "000001": (1242, 375), "000002": (1242, 375)}

failures = []


def check(cond, what):
    if not cond:
        failures.append(what)
        print("FAIL:", what)


def run(*args):
    r = subprocess.run([SP, *args], capture_output=True, text=True)
    return r.returncode, r.stdout, r.stderr


def tree_hash(d):
    """Every file's path, content and inode: a rename shows too."""
    h = hashlib.sha256()
    for root, dirs, files in os.walk(d):
        dirs.sort()
        for f in sorted(files):
            p = os.path.join(root, f)
            h.update(os.path.relpath(p, d).encode() + b"\0")
            h.update(str(os.stat(p).st_ino).encode() + b"\0")
            with open(p, "rb") as fh:
                h.update(hashlib.sha256(fh.read()).digest())
    return h.hexdigest()


def make_kitti(d):
    for sub in ("image_2", "calib", "label_2"):
        os.makedirs(os.path.join(d, sub))
    rng = np.random.default_rng(1)
    for stem, (w, h) in SIZES.items():
        img = rng.integers(0, 256, (h, w, 3), dtype=np.uint8)
        assert cv2.imwrite(os.path.join(d, "image_2", stem + ".png"), img)
        with open(os.path.join(d, "calib", stem + ".txt"), "w") as f:
            f.write(CALIB)
        if stem in LABELS:
            with open(os.path.join(d, "label_2", stem + ".txt"), "w") as f:
                f.write(LABELS[stem])


def make_db(d):
    os.makedirs(os.path.join(d, "environments"))
    os.makedirs(os.path.join(d, "hdri"))
    with open(os.path.join(d, "database.xml"), "w") as f:
        f.write('<?xml version="1.0"?>\n<database format="1" name="kitti">\n'
                '  <class name="car" id="1"/>\n</database>\n')
    with open(os.path.join(d, "environments", "sky.xml"), "w") as f:
        f.write('<environment id="sky" file="hdri/sky.hdr"/>\n')
    assert cv2.imwrite(os.path.join(d, "hdri", "sky.hdr"),
                       np.full((8, 16, 3), 0.5, np.float32))


if os.path.isdir(WORK):
    shutil.rmtree(WORK)
os.makedirs(WORK)
kitti, db = os.path.join(WORK, "kitti"), os.path.join(WORK, "db")
make_kitti(kitti)
make_db(db)
rc, out, err = run("check", "--db", db)
check(rc == 0, f"the empty database checks: {rc} {err}")

# --- a good import ------------------------------------------------------
rc, out, err = run("import-kitti", kitti, "--db", db, "--height", "1.73", "--pitch", "0.5",
                   "--tags", "street day", "--pool", "train val", "--lighting", "sky")
check(rc == 0, f"import exits 0: {rc} {err}")
fx, cx, cy = 707.0493, 604.0814, 180.5066
for stem, (w, h) in SIZES.items():
    p = os.path.join(db, "backgrounds", f"kitti_{stem}.xml")
    check(os.path.isfile(p), f"{p} written")
    if not os.path.isfile(p):
        continue
    bg = ET.parse(p).getroot()
    check(bg.tag == "background" and bg.get("id") == f"kitti_{stem}", "id")
    check(bg.get("image") == f"photos/kitti/image_2/{stem}.png", "image path")
    check((int(bg.get("width")), int(bg.get("height"))) == (w, h),
          f"size {bg.get('width')}x{bg.get('height')} == {w}x{h} (cv2)")
    check(bg.get("tags") == "street day" and bg.get("pool") == "train val", "tags and pool")
    cam = bg.find("camera")
    check(cam is not None and cam.get("kitti") == f"photos/kitti/calib/{stem}.txt"
          and cam.get("camera") == "2", "camera element")
    g = bg.find("ground")
    check(g is not None and float(g.get("height")) == 1.73 and float(g.get("pitch")) == 0.5
          and float(g.get("roll")) == 0, "ground element")
    check(bg.find("lighting").get("environment") == "sky", "lighting element")
    lab = bg.find("labels")
    if stem in LABELS:
        check(lab is not None and lab.get("kitti") == f"photos/kitti/label_2/{stem}.txt",
              "labels element")
        with open(os.path.join(db, "photos/kitti/label_2", stem + ".txt")) as f:
            check(f.read() == LABELS[stem], "label file copied")
    else:
        check(lab is None, "no labels element without a label file")
    # the copies are the originals, and the photo decodes to the same pixels
    for sub, ext in (("image_2", ".png"), ("calib", ".txt")):
        with open(os.path.join(kitti, sub, stem + ext), "rb") as a, \
                open(os.path.join(db, "photos/kitti", sub, stem + ext), "rb") as b:
            check(a.read() == b.read(), f"{sub}/{stem}{ext} copied byte for byte")
    # P2 of the copied calibration is K [I | t] with K's numbers (OpenCV
    # convention, as KITTI writes it)
    with open(os.path.join(db, "photos/kitti/calib", stem + ".txt")) as f:
        rows = {ln.split(":")[0]: np.array(ln.split(":")[1].split(), float)
                for ln in f if ":" in ln}
    P2 = rows["P2"].reshape(3, 4)
    check(abs(P2[0, 0] - fx) < 1e-9 and abs(P2[0, 2] - cx) < 1e-9 and abs(P2[1, 2] - cy) < 1e-9,
          "P2 numbers")
rc, out, err = run("check", "--db", db)
check(rc == 0, f"synthpipe check passes after the import: {rc} {err}")
leftovers = [f for r, _, fs in os.walk(db) for f in fs if ".tmp-" in f]
check(not leftovers, f"no temporaries left: {leftovers}")

# --- importing again changes nothing --------------------------------------
before = tree_hash(db)
rc, out, err = run("import-kitti", kitti, "--db", db, "--height", "1.73", "--pitch", "0.5",
                   "--tags", "street day", "--pool", "train val", "--lighting", "sky")
check(rc == 0 and "0 files written" in out, f"second import writes nothing: {rc} {out} {err}")
check(tree_hash(db) == before, "second import leaves every file (and inode) alone")

# --first and --count select frames by number
db2 = os.path.join(WORK, "db2")
make_db(db2)
rc, out, err = run("import-kitti", kitti, "--db", db2, "--first", "1", "--count", "1")
check(rc == 0, f"--first 1 --count 1: {rc} {err}")
check(sorted(os.listdir(os.path.join(db2, "backgrounds"))) == ["kitti_000001.xml"],
      "only frame 000001 imported")
bg = ET.parse(os.path.join(db2, "backgrounds", "kitti_000001.xml")).getroot()
check(float(bg.find("ground").get("height")) == 1.65 and bg.get("tags") is None,
      "defaults: height 1.65, no tags")
check(run("check", "--db", db2)[0] == 0, "db2 checks")


# --- bad folders: exit 2, file:line, nothing written ----------------------
def bad_case(name, mutate, expect):
    d = os.path.join(WORK, "bad_" + name)
    make_kitti(d)
    mutate(d)
    dbb = os.path.join(WORK, "db_" + name)
    make_db(dbb)
    before = tree_hash(dbb)
    rc, out, err = run("import-kitti", d, "--db", dbb)
    check(rc == 2, f"{name}: exit 2, got {rc}")
    for e in expect:
        check(e.format(d=d) in err, f"{name}: stderr has {e.format(d=d)!r}: {err!r}")
    check(tree_hash(dbb) == before, f"{name}: database unchanged")


def missing_calib(d):
    os.remove(os.path.join(d, "calib", "000002.txt"))


def malformed_calib(d):
    with open(os.path.join(d, "calib", "000001.txt"), "w") as f:
        f.write(CALIB.replace("P2: 7.070493000000e+02 0", "P2: 7.070493000000e+02 zero"))


def unreadable_image(d):
    with open(os.path.join(d, "image_2", "000000.png"), "w") as f:
        f.write("not a png")


bad_case("missing_calib", missing_calib, ["{d}/image_2/000002.png: ", "calib/000002.txt"])
bad_case("malformed_calib", malformed_calib, ["{d}/calib/000001.txt:3: "])
bad_case("unreadable_image", unreadable_image, ["{d}/image_2/000000.png: "])


def everything(d):
    missing_calib(d)
    malformed_calib(d)
    unreadable_image(d)
    with open(os.path.join(d, "label_2", "000001.txt"), "a") as f:
        f.write("Car 0.00 0\n")


bad_case("all", everything, ["{d}/image_2/000002.png: ", "{d}/calib/000001.txt:3: ",
                             "{d}/image_2/000000.png: ", "{d}/label_2/000001.txt:4: "])

# bad options
for args, what in ((["--camera", "4"], "camera 4"), (["--pool", "holdout"], "pool"),
                   (["--lighting", "nope"], "unknown environment"),
                   (["--height", "0"], "height 0"), (["--tags", "a,b"], "tag syntax")):
    dbb = os.path.join(WORK, "db_opt")
    if os.path.isdir(dbb):
        shutil.rmtree(dbb)
    make_db(dbb)
    before = tree_hash(dbb)
    rc, out, err = run("import-kitti", kitti, "--db", dbb, *args)
    check(rc == 2 and err, f"{what}: exit 2 with a message, got {rc} {err!r}")
    check(tree_hash(dbb) == before, f"{what}: database unchanged")

if failures:
    print(f"{len(failures)} failures")
    sys.exit(1)
print("import-kitti: all checks passed")
