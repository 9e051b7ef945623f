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
- two runs give byte-identical scenes.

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

if fails:
    print("%d check(s) failed" % len(fails))
    sys.exit(1)
print("all checks passed")
