#!/usr/bin/env python3
"""The lens models of the image processing stage against OpenCV.

    test_post_opencv.py POST_TOOL

For KITTI's published P2 intrinsics and for a skew-free generic camera, and
for several Brown-Conrady (k1 k2 p1 p2 k3 [k4 k5 k6]) and fisheye (k1..k4)
coefficient sets:

1. forward: the distorted position of every pixel centre of the image equals
   cv2.projectPoints / cv2.fisheye.projectPoints of its ray within 0.01 px;
2. inverse: for every output pixel, the source position of synthpipe's warp
   map projects back onto that pixel (OpenCV again) within 0.01 px;
3. images: a pinhole image distorted by synthpipe and undistorted by
   cv2.undistort / cv2.fisheye.undistortImage comes back within the error
   of the two bilinear resamplings (measured against resampling the same
   image twice through the identity).

synthpipe's K puts pixel centres at i + 0.5, OpenCV's at integers: the
OpenCV matrix has cx - 0.5, cy - 0.5.  Exit 0 when every check holds.
"""
import subprocess
import sys

import cv2
import numpy as np

TOOL = sys.argv[1]
TOL_PX = 0.01

CAMERAS = {
    # name: (W, H, fx, fy, cx, cy) in synthpipe's convention
    "kitti_p2": (1242, 375, 721.5377, 721.5377, 609.5593 + 0.5, 172.854 + 0.5),
    "vga": (640, 480, 520.0, 515.0, 322.0, 236.5),
}
BROWN = [
    [-0.3691481, 0.1968681, 0.001353473, 0.0005677587, -0.06770705],   # KITTI-like
    [-0.12, 0.02, -0.0008, 0.0011, 0.0],
    [0.08, -0.015, 0.0, 0.0, 0.002],                                      # pincushion
    [-0.25, 0.05, 0.0002, -0.0003, 0.0, 0.03, -0.01, 0.002],              # rational
]
FISHEYE = [
    [-0.013, -0.0045, 0.0011, -0.0002],
    [0.05, -0.02, 0.004, -0.0003],
]


def run(args, data=None):
    r = subprocess.run([TOOL] + [str(a) for a in args], input=data, capture_output=True,
                       check=True)
    return r.stdout


def lens_args(model, cam, coeffs):
    _, _, fx, fy, cx, cy = cam
    return [model, repr(fx), repr(fy), repr(cx), repr(cy), "0"] + [repr(c) for c in coeffs]


def cv_k(cam):
    _, _, fx, fy, cx, cy = cam
    return np.array([[fx, 0, cx - 0.5], [0, fy, cy - 0.5], [0, 0, 1]], dtype=np.float64)


def cv_project(model, cam, coeffs, rays):
    """rays: N x 3 -> N x 2 pixels in synthpipe's convention."""
    k = cv_k(cam)
    pts = rays.reshape(-1, 1, 3).astype(np.float64)
    z = np.zeros(3)
    if model == "brown":
        out, _ = cv2.projectPoints(pts, z, z, k, np.array(coeffs, dtype=np.float64))
    else:
        out, _ = cv2.fisheye.projectPoints(pts, z, z, k, np.array(coeffs, dtype=np.float64))
    return out.reshape(-1, 2) + 0.5


def rays_of(cam, uv):
    _, _, fx, fy, cx, cy = cam
    x = (uv[:, 0] - cx) / fx
    y = (uv[:, 1] - cy) / fy
    return np.stack([x, y, np.ones_like(x)], axis=1)


def check_forward(model, cam, coeffs):
    w, h = cam[0], cam[1]
    u, v = np.meshgrid(np.arange(w) + 0.5, np.arange(h) + 0.5)
    uv = np.stack([u.ravel(), v.ravel()], axis=1)
    text = "\n".join("%.17g %.17g" % (a, b) for a, b in uv).encode()
    ours = np.array(run(["distort"] + lens_args(model, cam, coeffs), text).split(),
                    dtype=np.float64).reshape(-1, 2)
    ref = cv_project(model, cam, coeffs, rays_of(cam, uv))
    err = np.abs(ours - ref).max()
    return err


def check_inverse(model, cam, coeffs):
    w, h = cam[0], cam[1]
    raw = run(["map", w, h] + lens_args(model, cam, coeffs))
    m = np.frombuffer(raw, dtype=np.float32).reshape(h, w, 2).astype(np.float64)
    valid = np.isfinite(m).all(axis=2)
    src = m[valid]
    back = cv_project(model, cam, coeffs, rays_of(cam, src))
    u, v = np.meshgrid(np.arange(w) + 0.5, np.arange(h) + 0.5)
    target = np.stack([u[valid], v[valid]], axis=1)
    # the map is stored as float32: its rounding (<= 2^-24 relative of up to
    # ~2000 px) is far below the tolerance, so it is part of what is checked
    return np.abs(back - target).max(), valid.mean()


def pattern(w, h):
    """A smooth RGB test image (low frequencies: bilinear error is small)."""
    y, x = np.mgrid[0:h, 0:w].astype(np.float64)
    img = np.stack([0.5 + 0.4 * np.sin(x / 23.0) * np.cos(y / 17.0),
                    0.5 + 0.4 * np.cos((x + y) / 31.0),
                    0.5 + 0.4 * np.sin(np.hypot(x - w / 2, y - h / 2) / 19.0)], axis=2)
    return img.astype(np.float32)


def check_images(model, cam, coeffs):
    w, h = cam[0], cam[1]
    img = pattern(w, h)
    dist = np.frombuffer(run(["warp", w, h, 3] + lens_args(model, cam, coeffs), img.tobytes()),
                         dtype=np.float32).reshape(h, w, 3)
    k = cv_k(cam)
    d = np.array(coeffs, dtype=np.float64)
    if model == "brown":
        back = cv2.undistort(dist, k, d)
    else:
        back = cv2.fisheye.undistortImage(dist, k, d, Knew=k)
    # compare inside the region that survives both ways (away from the
    # borders, where the distorted image has no data)
    mask = np.zeros((h, w), dtype=bool)
    mask[h // 6: h - h // 6, w // 6: w - w // 6] = True
    mask &= (back > 0).all(axis=2)
    err = np.abs(back - img)[mask].max()
    # the baseline: the same image through two bilinear half-pixel shifts
    m1 = np.float32([[1, 0, 0.37], [0, 1, -0.29]])
    m2 = np.float32([[1, 0, -0.37], [0, 1, 0.29]])
    twice = cv2.warpAffine(cv2.warpAffine(img, m1, (w, h)), m2, (w, h))
    base = np.abs(twice - img)[mask].max()
    return err, base


def main():
    failures = 0
    for cname, cam in CAMERAS.items():
        for model, sets in (("brown", BROWN), ("fisheye", FISHEYE)):
            for coeffs in sets:
                fe = check_forward(model, cam, coeffs)
                ie, frac = check_inverse(model, cam, coeffs)
                me, base = check_images(model, cam, coeffs)
                ok = fe <= TOL_PX and ie <= TOL_PX and me <= 3 * base + 1e-4 and frac > 0.5
                print("%-8s %-7s %-62s forward %.2e px, inverse %.2e px (%.1f %% of pixels "
                      "have one), undistorted image %.2e (two-resampling baseline %.2e) %s"
                      % (cname, model, coeffs, fe, ie, 100 * frac, me, base,
                         "ok" if ok else "FAILED"))
                failures += not ok
    print("%d passed, %d failed" % (len(CAMERAS) * (len(BROWN) + len(FISHEYE)) - failures,
                                    failures))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
