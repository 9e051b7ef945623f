#!/usr/bin/env python3
"""The scenario <background> end to end through `synthpipe sample`, with OpenCV
as the camera oracle (docs/format-scenario.md#background):

- a copy of the bundled materials_db gets a KITTI-like background (the
  published P2 intrinsics in OpenCV's convention, 1242 x 375, the camera
  1.65 m above a ground pitched 2 degrees down and rolled 1 degree) with a
  lane marked in pixels;
- the scenes that `synthpipe sample` writes have the photo's size, an
  intrinsics camera whose K is the photo's (back in OpenCV's convention:
  cx - 0.5, cy - 0.5), a catcher ground and the <background> element;
- every car placed along the lane: cv2.projectPoints of its origin, with the
  scene's camera turned into OpenCV's rvec/tvec, lies on the marked lane
  (the pixel polyline) within 1e-6 px, and its +X axis points along the
  lane's ground direction (the lane's pixels back-projected onto z = 0 with
  numpy) within 1e-9 rad;
- two runs give byte-identical scenes;
- through a background's lens (a barrel and a pincushion distortion): every
  block placed is inside the distorted picture (cv2.projectPoints with the
  lens, corners and points along its edges), barrel lets blocks in that the
  pinhole frame would cut, and footprints with occupancy="true" land on
  free floor;
- through lenses that fold (k1 = -0.5; k1 = -0.45 with k2 = 0.06, whose
  curve turns up again past the fold): no point of a placed block is past
  the fold (computed with numpy's roots of d r_d / d r), blocks close to it
  are placed, and the placement rectangle holds points past the fold that
  cv2.projectPoints maps into the picture (the ones the guard keeps out).

    test_bgscene_opencv.py SYNTHPIPE SOURCE_DIR WORKDIR
"""
import os
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET

import cv2
import numpy as np

CLI, SRC, WORK = sys.argv[1], sys.argv[2], sys.argv[3]
fails = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        fails.append(what)


shutil.rmtree(WORK, ignore_errors=True)
os.makedirs(WORK)
DB = os.path.join(WORK, "db")
shutil.copytree(os.path.join(SRC, "materials_db"), DB)
os.makedirs(os.path.join(DB, "backgrounds"))
os.makedirs(os.path.join(DB, "photos"))
W, H = 1242, 375
FX, FY, CX, CY = 721.5377, 721.5377, 609.5593, 172.854
LANE = [(700.0, 375.0), (655.0, 250.0), (640.0, 200.0)]
cv2.imwrite(os.path.join(DB, "photos", "road.png"), np.zeros((H, W, 3), np.uint8))
with open(os.path.join(DB, "backgrounds", "road.xml"), "w") as f:
    f.write('<?xml version="1.0"?>\n'
            '<background id="road" image="photos/road.png" width="%d" height="%d">\n'
            '  <camera convention="opencv" fx="%r" fy="%r" cx="%r" cy="%r"/>\n'
            '  <ground height="1.65" pitch="2" roll="1"/>\n'
            '  <trajectory name="lane" points="%s"/>\n'
            '</background>\n' % (W, H, FX, FY, CX, CY,
                                 " ".join("%r %r" % p for p in LANE)))
SCEN = os.path.join(WORK, "lane.xml")
with open(SCEN, "w") as f:
    f.write('<?xml version="1.0"?>\n<scenario format="1" name="lane">\n'
            '  <sampling samples="24" seed="3"/>\n  <image spp="1"/>\n'
            '  <background ids="road"/>\n'
            '  <object name="car" max="2"><model classes="car"/>\n'
            '    <yaw><choice values="0 180"/></yaw>\n'
            '    <place spacing="1" attempts="64"><trajectory/></place><material slot="*"/>\n'
            '  </object>\n</scenario>\n')

outs = []
for run in (1, 2):
    out = os.path.join(WORK, "out%d" % run)
    r = subprocess.run([CLI, "sample", SCEN, "--db", DB, "--out", out], capture_output=True,
                       text=True)
    check(r.returncode == 0, "synthpipe sample run %d (%s)" % (run, r.stderr.strip()))
    outs.append(out)
names = sorted(n for n in os.listdir(outs[0]) if n.startswith("scene_"))
check(len(names) == 24, "24 scenes")
same = all(open(os.path.join(outs[0], n), "rb").read() == open(os.path.join(outs[1], n), "rb").read()
           for n in names)
check(same, "two runs: byte-identical scenes")


def to_opencv(m):
    """OpenGL camera-to-world (camera looks down -Z, +Y up) -> OpenCV rvec, tvec."""
    R, c = m[:3, :3], m[:3, 3]
    flip = np.diag([1.0, -1.0, -1.0])
    Rcv = flip @ R.T
    tcv = -Rcv @ c
    rvec, _ = cv2.Rodrigues(Rcv)
    return rvec, tcv


def seg_dist(p, a, b):
    a, b, p = np.asarray(a), np.asarray(b), np.asarray(p)
    d = b - a
    u = np.clip(np.dot(p - a, d) / np.dot(d, d), 0, 1)
    return float(np.linalg.norm(p - (a + u * d)))


placed = 0
worst_px = 0.0
worst_angle = 0.0
for n in names:
    root = ET.parse(os.path.join(outs[0], n)).getroot()
    img = root.find("image")
    cam = root.find("camera")
    bg = root.find("background")
    ok = (img.get("width") == str(W) and img.get("height") == str(H) and
          cam.get("projection") == "intrinsics" and bg is not None and bg.get("id") == "road"
          and root.find("ground").get("mode") == "catcher")
    if n == names[0] or not ok:
        check(ok, "%s: the photo's size, an intrinsics camera, a catcher, <background>" % n)
    K = np.array([[float(cam.get("fx")), float(cam.get("skew")), float(cam.get("cx")) - 0.5],
                  [0, float(cam.get("fy")), float(cam.get("cy")) - 0.5], [0, 0, 1]])
    if n == names[0]:
        check(np.allclose(K, [[FX, 0, CX], [0, FY, CY], [0, 0, 1]], atol=1e-9, rtol=0),
              "the scene's K in OpenCV's convention is the photo's")
    m = np.array([float(v) for v in cam.find("matrix").text.split()]).reshape(4, 4)
    rvec, tvec = to_opencv(m)
    # the lane on the ground: the pixels' rays (synthpipe convention: pixel
    # centres at +0.5) meet z = 0
    Kinv = np.linalg.inv(K)
    ground = []
    for (u, v) in LANE:
        d_cv = Kinv @ np.array([u - 0.5, v - 0.5, 1.0])
        d_gl = np.array([d_cv[0], -d_cv[1], -d_cv[2]])
        d = m[:3, :3] @ d_gl
        t = -m[2, 3] / d[2]
        ground.append(m[:3, 3] + t * d)
    for obj in root.findall("object"):
        T = np.array([float(v) for v in obj.find("transform").text.split()]).reshape(4, 4)
        origin = T[:3, 3].copy()
        origin[2] = 0.0   # the model's origin straight below, on the ground
        px, _ = cv2.projectPoints(origin.reshape(1, 3), rvec, tvec, K, None)
        p = px.reshape(2) + 0.5   # back to synthpipe's pixel convention
        dist = min(seg_dist(p, LANE[k], LANE[k + 1]) for k in range(len(LANE) - 1))
        worst_px = max(worst_px, dist)
        # the segment the car is on, and the lane's direction there
        k = min(range(len(LANE) - 1), key=lambda k: seg_dist(p, LANE[k], LANE[k + 1]))
        lane_dir = ground[k + 1][:2] - ground[k][:2]
        x_axis = T[:2, 0]
        ang = np.arctan2(x_axis[1], x_axis[0]) - np.arctan2(lane_dir[1], lane_dir[0])
        ang = abs((ang + np.pi / 2) % np.pi - np.pi / 2)   # along or against (yaw 0 or 180)
        worst_angle = max(worst_angle, ang)
        placed += 1
print("cars placed: %d, farthest from the lane %.3g px, worst heading %.3g rad"
      % (placed, worst_px, worst_angle))
check(placed >= 24, "cars placed along the lane")
check(worst_px < 1e-6, "every car's ground point projects onto the marked lane (cv2.projectPoints)")
check(worst_angle < 1e-9, "every car's +X axis is along the lane")


# --- the lens: placement checks through the background's distortion -------
# Blocks (a unit cube scaled 0.6: its box is known exactly) on the ground of
# a 640 x 360 photo seen through a barrel lens (k1 < 0: the picture sees
# beyond the pinhole frame) and a pincushion one (k1 > 0: it sees less), the
# right half of the photo taken in the occupancy map.  Every block placed
# (`inside`, the default) is inside the distorted picture by
# cv2.projectPoints with the lens: its corners and 16 points along each of
# its 12 edges; with occupancy="true", an 11 x 11 grid of its footprint
# projects onto free floor.
LW, LH = 640, 360
LK = np.array([[600.0, 0, 320 - 0.5], [0, 600.0, 180 - 0.5], [0, 0, 1]])
LENSES = {"barrel": (-0.3, 0.05, 0.001, -0.001, 0.0), "pincushion": (0.2, 0.0, 0.0, 0.0, 0.0),
          # lenses that fold inside the picture's reach (the fold guard): a
          # strong barrel, and one whose curve turns up again past its fold
          "fold": (-0.5, 0.0, 0.0, 0.0, 0.0), "farbranch": (-0.45, 0.06, 0.0, 0.0, 0.0)}


def fold_radius(k):
    """Where r_d = r (1 + k1 r^2 + k2 r^4 + k3 r^6) first turns back: the
    least positive root s = r^2 of d r_d / d r = 1 + 3 k1 s + 5 k2 s^2 + 7 k3 s^3
    (numpy's polynomial roots; None when it never folds)."""
    real = fold_roots(k)
    return real[0] if real else None


def fold_roots(k):
    """The radii where d r_d / d r changes sign, increasing."""
    roots = np.roots([7 * k[4], 5 * k[1], 3 * k[0], 1.0])
    return sorted(np.sqrt(r.real) for r in roots if abs(r.imag) < 1e-12 and r.real > 0)


def radial(k, r):
    s = r * r
    return r * (1 + k[0] * s + k[1] * s * s + k[4] * s ** 3)


def side_radius(k, rf):
    """The pinhole radius, before the fold, that the lens puts at the
    picture's side edge (320 px from the centre at fx 600): bisection."""
    lo, hi = 0.0, rf
    if radial(k, rf) <= 320 / 600.0:
        return rf
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if radial(k, mid) < 320 / 600.0 else (lo, mid)
    return lo
cv2.imwrite(os.path.join(DB, "photos", "wide.png"), np.zeros((LH, LW, 3), np.uint8))
free = np.zeros((LH, LW), np.uint8)
free[:, :LW // 2] = 255
cv2.imwrite(os.path.join(DB, "photos", "wide_free.png"), free)
os.makedirs(os.path.join(DB, "models"), exist_ok=True)
with open(os.path.join(DB, "models", "test_block.xml"), "w") as f:
    f.write('<model id="test_block" class="crate"><primitive shape="cube" size="1"/>'
            '<slot name="surface" tags="wood"/></model>\n')
for name, k in LENSES.items():
    with open(os.path.join(DB, "backgrounds", "wide_%s.xml" % name), "w") as f:
        f.write('<?xml version="1.0"?>\n'
                '<background id="wide_%s" image="photos/wide.png" width="%d" height="%d">\n'
                '  <camera convention="opencv" fx="600" fy="600" cx="319.5" cy="179.5"/>\n'
                '  <ground height="1.65" pitch="8" roll="0"/>\n'
                '  <distortion k1="%r" k2="%r" p1="%r" p2="%r" k3="%r"/>\n'
                '  <occupancy file="photos/wide_free.png"/>\n'
                '</background>\n' % ((name, LW, LH) + k))


def lens_project(pts, rvec, tvec, k):
    q, _ = cv2.projectPoints(np.asarray(pts, float).reshape(-1, 1, 3), rvec, tvec, LK,
                             np.array(k, float))
    return q.reshape(-1, 2) + 0.5   # synthpipe's pixel convention


t = np.linspace(0, 1, 17)
EDGES = np.array([[a, b, c] for a in (-0.5, 0.5) for b in (-0.5, 0.5) for c in t - 0.5] +
                 [[a, c, b] for a in (-0.5, 0.5) for b in (-0.5, 0.5) for c in t - 0.5] +
                 [[c, a, b] for a in (-0.5, 0.5) for b in (-0.5, 0.5) for c in t - 0.5])
g11 = np.linspace(-0.5, 0.5, 11)
FOOT = np.array([[x, y, -0.5] for x in g11 for y in g11])
for name, k in LENSES.items():
    for occupancy in ("false", "true"):
        scen = os.path.join(WORK, "lens_%s_%s.xml" % (name, occupancy))
        with open(scen, "w") as f:
            f.write('<?xml version="1.0"?>\n<scenario format="1" name="lens">\n'
                    '  <sampling samples="40" seed="5"/>\n  <image spp="1"/>\n'
                    '  <background ids="wide_%s"/>\n'
                    '  <object name="block" max="4"><model ids="test_block"/>'
                    '<scale><fixed value="0.6"/></scale>'
                    '<yaw><uniform min="0" max="360"/></yaw>\n'
                    '    <place attempts="64" occupancy="%s"><rect min="-9 2.5" max="9 14"/>'
                    '</place><material slot="*"/>\n'
                    '  </object>\n</scenario>\n' % (name, occupancy))
        out = os.path.join(WORK, "lens_%s_%s" % (name, occupancy))
        r = subprocess.run([CLI, "sample", scen, "--db", DB, "--out", out], capture_output=True,
                           text=True)
        check(r.returncode == 0, "%s lens, occupancy %s: synthpipe sample (%s)"
              % (name, occupancy, r.stderr.strip()))
        placed = beyond = 0
        worst_in = np.inf      # the smallest margin of a block's image inside the picture
        worst_free = True
        rf = fold_radius(k)
        worst_r = 0.0          # the largest pinhole radius of a placed block (normalised)
        folded = None          # ground points past the fold that cv2 puts in the picture
        far = None             # of them, those where the curve has turned up again
        for n in sorted(x for x in os.listdir(out) if x.startswith("scene_")):
            root = ET.parse(os.path.join(out, n)).getroot()
            cam = root.find("camera")
            bg = root.find("background")
            m = np.array([float(v) for v in cam.find("matrix").text.split()]).reshape(4, 4)
            rvec, tvec = to_opencv(m)
            if n.endswith("00000000.xml"):
                check(bg.get("distortion") == " ".join("%.17g" % v for v in k) or
                      np.allclose([float(v) for v in bg.get("distortion").split()], k),
                      "%s: the scene's background has the lens" % name)
            if rf is not None and folded is None:
                # a grid over the placement rectangle at a block's centre
                # height: the points past the fold that the model (cv2,
                # which knows no fold) maps into the picture are the ones
                # the guard must keep out
                gx, gy = np.meshgrid(np.linspace(-9, 9, 181), np.linspace(2.5, 14, 116))
                g = np.c_[gx.ravel(), gy.ravel(), np.full(gx.size, 0.3)]
                pin = lens_project(g, rvec, tvec, (0, 0, 0, 0, 0))
                rn = np.hypot((pin[:, 0] - 320) / 600.0, (pin[:, 1] - 180) / 600.0)
                q = lens_project(g, rvec, tvec, k)
                inside = (q[:, 0] > 5) & (q[:, 0] < LW - 5) & (q[:, 1] > 5) & (q[:, 1] < LH - 5)
                cam = (np.asarray(cv2.Rodrigues(rvec)[0]) @ g.T).T + tvec.reshape(1, 3)
                folded = int((inside & (rn > 1.02 * rf) & (cam[:, 2] > 0)).sum())
                turns = fold_roots(k)
                far = int((inside & (rn > turns[1]) & (cam[:, 2] > 0)).sum()) \
                    if len(turns) > 1 else None
            for obj in root.findall("object"):
                T = np.array([float(v) for v in obj.find("transform").text.split()]).reshape(4, 4)
                world = (T @ np.c_[EDGES, np.ones(len(EDGES))].T).T[:, :3]
                px = lens_project(world, rvec, tvec, k)
                if rf is not None:
                    pin = lens_project(world, rvec, tvec, (0, 0, 0, 0, 0))
                    worst_r = max(worst_r, float(np.hypot((pin[:, 0] - 320) / 600.0,
                                                          (pin[:, 1] - 180) / 600.0).max()))
                margin = min(px[:, 0].min(), px[:, 1].min(), LW - px[:, 0].max(),
                             LH - px[:, 1].max())
                worst_in = min(worst_in, margin)
                pin = lens_project(world, rvec, tvec, (0, 0, 0, 0, 0))
                beyond += bool((pin < 0).any() or (pin[:, 0] > LW).any() or (pin[:, 1] > LH).any())
                if occupancy == "true":
                    foot = (T @ np.c_[FOOT, np.ones(len(FOOT))].T).T[:, :3]
                    foot[:, 2] = 0
                    q = lens_project(foot, rvec, tvec, k)
                    i = np.floor(q).astype(int)
                    ok = ((i[:, 0] >= 0) & (i[:, 0] < LW) & (i[:, 1] >= 0) & (i[:, 1] < LH)).all()
                    worst_free &= bool(ok and (free[i[:, 1], i[:, 0]] > 0).all())
                placed += 1
        print("%s lens, occupancy %s: %d blocks placed, %d of them reaching beyond the pinhole "
              "frame; smallest margin inside the distorted picture %.4f px"
              % (name, occupancy, placed, beyond, worst_in))
        check(placed >= 60, "%s lens, occupancy %s: blocks placed" % (name, occupancy))
        # the points the sampler checks (corners, every 8th of an edge)
        # exactly; between them the lens bends an edge by well under 0.01 px
        check(worst_in > -0.01, "%s lens, occupancy %s: every block inside the distorted "
              "picture (cv2.projectPoints with the lens)" % (name, occupancy))
        if rf is not None:
            reach = side_radius(k, rf)
            print("%s lens, occupancy %s: fold at r = %.6f, the picture's side at r = %.6f; "
                  "placed blocks reach r = %.6f; %s grid points past the fold map into the "
                  "picture (%s where the curve has turned up again)"
                  % (name, occupancy, rf, reach, worst_r, folded, far))
            check(worst_r < rf, "%s lens, occupancy %s: no block placed past the fold "
                  "(every point of every block before it)" % (name, occupancy))
            check(worst_r > 0.8 * reach, "%s lens, occupancy %s: blocks close to the fold or "
                  "the picture's side, before the fold, are kept" % (name, occupancy))
            if len(fold_roots(k)) > 1:
                check(far is not None and far > 0, "%s lens: the rectangle holds points where "
                      "the curve has turned up again that the model maps into the picture"
                      % name)
            check(folded is not None and folded > 0, "%s lens: the rectangle holds points past "
                  "the fold that the model maps into the picture (what the guard keeps out)"
                  % name)
        if name == "barrel" and occupancy == "false":
            check(beyond > 0, "barrel lens: blocks the pinhole frame would cut are inside the "
                  "picture through the lens, and placed")
        if occupancy == "true":
            check(worst_free, "%s lens: every footprint on free floor through the lens" % name)

if fails:
    print("%d check(s) failed" % len(fails))
    sys.exit(1)
print("all checks passed")
