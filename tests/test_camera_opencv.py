#!/usr/bin/env python3
"""Calibrated cameras (synthpipe/camera.h) and KITTI calibrations
(synthpipe/kitti.h) against OpenCV (issue 12's acceptance):

- K -> OpenGL frustum: the pixel of a 3-D point through sp_camera_frustum's matrix
  (clip, NDC, viewport) and through sp_camera_project equals cv2.projectPoints within
  1e-6 px, for KITTI's published P2 intrinsics (fx = fy = 721.5377, cx 609.5593,
  cy 172.854, 1242 x 375) and, for a skewed K (which cv2.projectPoints ignores), the
  normalised points of cv2.projectPoints mapped by cv2.transform with K's 2x3 rows;
- pixel -> ground -> pixel round trip within 1e-6 px, and the ground point seen by
  cv2.projectPoints with the pose's rvec/tvec at the same pixel;
- a KITTI calibration file: K and the offset t = K^-1 P[:, 3] of P2 as numpy solves
  them.

    test_camera_opencv.py CAMERA_TOOL WORKDIR
"""
import os
import subprocess
import sys

import cv2
import numpy as np

TOOL, WORK = sys.argv[1], sys.argv[2]
os.makedirs(WORK, exist_ok=True)
fails = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        fails.append(what)


def run(args, stdin=""):
    r = subprocess.run([TOOL] + [str(a) for a in args], input=stdin, capture_output=True,
                       text=True)
    if r.returncode != 0:
        raise SystemExit("camera_tool %s: exit %d: %s" % (args[0], r.returncode, r.stderr))
    return r.stdout


rng = np.random.default_rng(12)


def points(n, w, h, k):
    """OpenCV camera-space points that project inside (and a bit outside) the image."""
    z = rng.uniform(1.0, 80.0, n)
    u = rng.uniform(-0.2 * w, 1.2 * w, n)
    v = rng.uniform(-0.2 * h, 1.2 * h, n)
    y = (v - k[1][2]) / k[1][1] * z
    x = ((u - k[0][2]) - k[0][1] * y / z) / k[0][0] * z
    return np.stack([x, y, z], 1)


def ours(k_cv, w, h, pts):
    # synthpipe's convention: cx, cy + 0.5
    fx, s, cx, fy, cy = k_cv[0][0], k_cv[0][1], k_cv[0][2], k_cv[1][1], k_cv[1][2]
    text = "".join("%.17g %.17g %.17g\n" % tuple(p) for p in pts)
    out = np.array([[float(t) for t in l.split()] for l in
                    run(["project", fx, fy, cx + 0.5, cy + 0.5, s, w, h], text).splitlines()])
    return out[:, 0:2] - 0.5, out[:, 2:4] - 0.5   # back to OpenCV's convention


# 1. KITTI's P2 intrinsics ----------------------------------------------------------
W, H = 1242, 375
K = np.array([[721.5377, 0, 609.5593], [0, 721.5377, 172.854], [0, 0, 1]])
pts = points(2000, W, H, K)
cv, _ = cv2.projectPoints(pts.reshape(-1, 1, 3), np.zeros(3), np.zeros(3), K, None)
cv = cv.reshape(-1, 2)
direct, frustum = ours(K, W, H, pts)
e1, e2 = np.abs(direct - cv).max(), np.abs(frustum - cv).max()
check(e1 < 1e-6, "KITTI P2: sp_camera_project = cv2.projectPoints (max %.2e px)" % e1)
check(e2 < 1e-6, "KITTI P2: through sp_camera_frustum = cv2.projectPoints (max %.2e px)" % e2)

# 2. a skewed K ---------------------------------------------------------------------
W2, H2 = 640, 480
Ks = np.array([[600.0, 12.5, 331.0], [0, 590.0, 227.0], [0, 0, 1]])
pts = points(2000, W2, H2, Ks)
norm, _ = cv2.projectPoints(pts.reshape(-1, 1, 3), np.zeros(3), np.zeros(3), np.eye(3), None)
cv = cv2.transform(norm, Ks[:2]).reshape(-1, 2)
direct, frustum = ours(Ks, W2, H2, pts)
e1, e2 = np.abs(direct - cv).max(), np.abs(frustum - cv).max()
check(e1 < 1e-6, "skewed K: sp_camera_project = OpenCV (max %.2e px)" % e1)
check(e2 < 1e-6, "skewed K: through sp_camera_frustum = OpenCV (max %.2e px)" % e2)

# 3. pixel -> ground -> pixel -------------------------------------------------------
for (hgt, pitch, roll, k_cv, w, h) in ((1.65, 0.0, 0.0, K, W, H), (1.65, 4.0, 1.5, K, W, H),
                                       (2.3, 25.0, -3.0, Ks, W2, H2)):
    pix = np.stack([rng.uniform(0, w, 500), rng.uniform(0, h, 500)], 1)
    fx, s, cx, fy, cy = k_cv[0][0], k_cv[0][1], k_cv[0][2], k_cv[1][1], k_cv[1][2]
    lines = run(["ground", hgt, pitch, roll, fx, fy, cx + 0.5, cy + 0.5, s],
                "".join("%.17g %.17g\n" % tuple(p) for p in pix)).splitlines()
    M = np.array([float(t) for t in lines[0].split()]).reshape(4, 4)
    got = [(p, l) for p, l in zip(pix, lines[1:]) if l != "none"]
    g = np.array([[float(t) for t in l.split()] for _, l in got])
    px = np.array([p for p, _ in got])
    rt = np.abs(g[:, 3:5] - px).max()
    name = "height %g pitch %g roll %g" % (hgt, pitch, roll)
    check(len(got) > 100, "%s: %d of 500 pixels see the ground" % (name, len(got)))
    check(rt < 1e-6, "%s: pixel -> ground -> pixel (max %.2e px)" % (name, rt))
    check(np.abs(g[:, 2]).max() == 0, "%s: ground points on z = 0" % name)
    # OpenCV: world -> OpenCV camera = diag(1, -1, -1) R^T (p - o)
    R, o = M[:3, :3], M[:3, 3]
    Rcv = np.diag([1.0, -1.0, -1.0]) @ R.T
    rvec, _ = cv2.Rodrigues(Rcv)
    tvec = -Rcv @ o
    if s == 0:
        cvp, _ = cv2.projectPoints(g[:, :3].reshape(-1, 1, 3), rvec, tvec, k_cv, None)
    else:
        nrm, _ = cv2.projectPoints(g[:, :3].reshape(-1, 1, 3), rvec, tvec, np.eye(3), None)
        cvp = cv2.transform(nrm, k_cv[:2])
    e = np.abs(cvp.reshape(-1, 2) - (px - 0.5)).max()
    check(e < 1e-6, "%s: the ground point through cv2.projectPoints (max %.2e px)" % (name, e))
    # the horizon: a level camera sees the ground only below the principal point row
    if pitch == 0 and roll == 0:
        above = [p for p, l in zip(pix, lines[1:]) if l == "none"]
        check(all(p[1] <= cy + 0.5 for p in above) and all(p[1] > cy + 0.5 for p in px),
              "%s: ground below the horizon (row cy) only" % name)

# 4. a KITTI calibration file ------------------------------------------------------
P2 = np.array([[721.5377, 0, 609.5593, 44.85728], [0, 721.5377, 172.854, 0.2163791],
               [0, 0, 1, 0.002745884]])
P0 = np.array([[721.5377, 0, 609.5593, 0], [0, 721.5377, 172.854, 0], [0, 0, 1, 0]])
P1 = P0.copy()
P1[0, 3] = -387.5744
P3 = P0.copy()
P3[:, 3] = [-339.5242, 2.199936, 0.002729905]
calib = os.path.join(WORK, "000000.txt")
with open(calib, "w") as f:
    for i, P in enumerate((P0, P1, P2, P3)):
        f.write("P%d: %s\n" % (i, " ".join("%.12e" % v for v in P.ravel())))
    f.write("R0_rect: %s\n" % " ".join("%.12e" % v for v in np.eye(3).ravel()))
    f.write("Tr_velo_to_cam: %s\n" % " ".join("%.12e" % v for v in np.hstack(
        [np.eye(3), np.zeros((3, 1))]).ravel()))
rows = {int(l.split()[0]): [float(t) for t in l.split()[1:]] for l in
        run(["kitti", calib]).splitlines()}
for i, P in enumerate((P0, P1, P2, P3)):
    fx, fy, cx, cy, s, *t = rows[i]
    Kp = P[:, :3]
    tt = np.linalg.solve(Kp, P[:, 3])
    ok = (abs(fx - Kp[0, 0]) < 1e-9 and abs(fy - Kp[1, 1]) < 1e-9 and
          abs(cx - (Kp[0, 2] + 0.5)) < 1e-9 and abs(cy - (Kp[1, 2] + 0.5)) < 1e-9 and s == 0 and
          np.abs(np.array(t) - tt).max() < 1e-12)
    check(ok, "KITTI P%d: K and t = K^-1 P[:, 3] = (%.6f, %.6f, %.6f)" % ((i,) + tuple(tt)))

if fails:
    sys.exit("%d checks failed" % len(fails))
print("all camera checks passed")
