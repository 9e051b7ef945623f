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
   image twice through the identity);
4. strong lenses (k1 = -0.35, fisheye) with overscan: the margins of the
   render, every output pixel (corners included) with a source inside the
   overscanned render (no unfilled border), positions as 1. and 2., the
   overscanned pinhole image distorted and undistorted by OpenCV back within
   the two-resampling error, ids resampled nearest-neighbour (never blended).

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


# Strong lenses that see beyond the pinhole frame (docs/post.md#overscan):
# the render is overscanned, and the distorted image must have no unfilled
# pixel, corners included.  The camera is chosen so that the model is
# invertible over the whole image (for k1 = -0.35 the fold is at a distorted
# radius of 0.65; VGA at fx 700 reaches 0.57).
STRONG = [
    ("vga700", (640, 480, 700.0, 700.0, 321.0, 239.5), "brown", [-0.35, 0.0, 0.0, 0.0, 0.0]),
    ("vga700", (640, 480, 700.0, 700.0, 321.0, 239.5), "brown",
     [-0.3, 0.04, 0.001, -0.0015, 0.0]),
    ("vga", CAMERAS["vga"], "fisheye", [-0.013, -0.0045, 0.0011, -0.0002]),
    ("vga", CAMERAS["vga"], "fisheye", [0.05, -0.02, 0.004, -0.0003]),
]


def smooth(x, y):
    """The smooth pattern at continuous pixel positions of the output grid."""
    return np.stack([0.5 + 0.4 * np.sin(x / 23.0) * np.cos(y / 17.0),
                     0.5 + 0.4 * np.cos((x + y) / 31.0),
                     0.5 + 0.4 * np.sin(np.hypot(x - 320, y - 240) / 19.0)],
                    axis=-1).astype(np.float32)


def check_strong(name, cam, model, coeffs):
    w, h = cam[0], cam[1]
    la = lens_args(model, cam, coeffs)
    left, top, right, bottom = [int(v) for v in run(["margins", w, h] + la).split()]
    fw, fh = w + left + right, h + top + bottom
    # the warp's source of every output pixel, corners included: in the film
    m = np.frombuffer(run(["map", w, h] + la), dtype=np.float32).reshape(h, w, 2)
    m = m.astype(np.float64)
    filled = (np.isfinite(m).all(axis=2) & (m[..., 0] >= -left) & (m[..., 1] >= -top) &
              (m[..., 0] <= w + right) & (m[..., 1] <= h + bottom))
    back = cv_project(model, cam, coeffs, rays_of(cam, m.reshape(-1, 2))).reshape(h, w, 2)
    u, v = np.meshgrid(np.arange(w) + 0.5, np.arange(h) + 0.5)
    inv_err = np.abs(back - np.stack([u, v], axis=2)).max()
    corners = [back[0, 0], back[0, -1], back[-1, 0], back[-1, -1]]
    fe = check_forward(model, cam, coeffs)
    # the film: the pattern over the output grid extended by the margins;
    # distorted with synthpipe's overscanned warp: no pixel without a source
    yy, xx = np.mgrid[0:fh, 0:fw].astype(np.float64)
    film = smooth(xx - left, yy - top)
    dist = np.frombuffer(run(["warpos", w, h, 3, "bilinear"] + la, film.tobytes()),
                         dtype=np.float32).reshape(h, w, 3)
    unfilled = int((dist < 0).any(axis=2).sum())
    # OpenCV undistorts it back to the pinhole image of the output grid
    k = cv_k(cam)
    d = np.array(coeffs, dtype=np.float64)
    if model == "brown":
        und = cv2.undistort(dist, k, d)
    else:
        und = cv2.fisheye.undistortImage(dist, k, d, Knew=k)
    pin = film[top:top + h, left:left + w]
    inner = np.zeros((h, w), dtype=bool)
    inner[2:-2, 2:-2] = True   # OpenCV's own border handling aside
    err = np.abs(und - pin)[inner].max()
    m1 = np.float32([[1, 0, 0.37], [0, 1, -0.29]])
    m2 = np.float32([[1, 0, -0.37], [0, 1, 0.29]])
    twice = cv2.warpAffine(cv2.warpAffine(pin, m1, (w, h)), m2, (w, h))
    base = np.abs(twice - pin)[inner].max()
    # ids: nearest-neighbour, never blended, the film pixel the map falls in
    rng = np.random.default_rng(7)
    ids = rng.integers(1, 1 << 20, size=(fh, fw)).astype(np.float32)
    got = np.frombuffer(run(["warpos", w, h, 1, "nearest"] + la, ids.tobytes()),
                        dtype=np.float32).reshape(h, w)
    sx = np.clip(np.floor(m[..., 0]).astype(int) + left, 0, fw - 1)
    sy = np.clip(np.floor(m[..., 1]).astype(int) + top, 0, fh - 1)
    ids_ok = (np.array_equal(got, ids[sy, sx]) and set(np.unique(got)) <= set(np.unique(ids)))
    ok = (filled.all() and unfilled == 0 and fe <= TOL_PX and inv_err <= TOL_PX and
          err <= 3 * base + 1e-4 and ids_ok and left > 0 and top > 0)
    print("%-8s %-7s %-40s overscan %d %d %d %d (%dx%d render): %d unfilled pixels, "
          "forward %.2e px, inverse %.2e px (corners %s), undistorted image %.2e "
          "(two-resampling baseline %.2e), ids %s %s"
          % (name, model, coeffs, left, top, right, bottom, fw, fh, unfilled, fe, inv_err,
             " ".join("(%.3f, %.3f)" % tuple(c) for c in corners), err, base,
             "nearest, never blended" if ids_ok else "WRONG", "ok" if ok else "FAILED"))
    return ok


def main():
    failures = 0
    for name, cam, model, coeffs in STRONG:
        failures += not check_strong(name, cam, model, coeffs)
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
    print("%d passed, %d failed" % (len(STRONG) + len(CAMERAS) * (len(BROWN) + len(FISHEYE)) -
                                    failures, failures))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
