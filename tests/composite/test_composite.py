# SPDX-License-Identifier: GPL-3.0-or-later
"""Compositing rendered objects into a photo (issue 12, docs/compositing.md).

A small database (a red cube, the bundled `city` HDRI) and a scenario with a
calibrated camera (K known), the HDRI as environment and a shadow-catcher
ground are sampled with the synthpipe program; the scene files of the test
are made from that scene by hand, following the scene-file contract of
<background> (docs/format-scene.md#background):

- the "photo": the same scene without the object and the ground, rendered by
  synthpipe (a rectilinear view of the HDRI with the known K), kept as a
  linear EXR (oiiotool takes its Combined channels) and as an 8-bit sRGB PNG;
- the full render: the scene as sampled (the HDRI as environment, the
  catcher);
- the composite: the scene plus <background image="..."/>.

Checks: (a) composite vs full render, rel_mad (docs/cycles-agreement.md) on
the object and shadow region <= 3 %, for the EXR and the PNG photo;
(b) occlusion by a depth map: a real wall nearer than the cube over the left
half hides it there, its labels count only the visible pixels; (c) the merged
COCO file (python json) and KITTI file (a parser written here): boxes agree
with masks, the 3-D box from the scene's transform; (d) distortion: the
cube's mask warped as cv2.projectPoints moves its pixels; (e) bad
backgrounds: file:line, exit 2, nothing written; (f) the same bytes with 1
and 2 threads; the composite hook with a real script, colour matching; (i) the
photo's COCO labels (a polygon, a compressed and an uncompressed RLE): the
visible mask, box and occlusion under the inserted cube against numpy, the
others unchanged, broken COCO files refused; (j) the whole chain: a database
background, a scenario <background>, `synthpipe sample` and `render`, the
composite against the full render; (k) the lens's overscan: a box outside the
pinhole frame that a barrel lens brings into the picture is composited and
labelled (mask, box, centre, pixels, COCO, KITTI) where cv2.projectPoints puts
it, every picture pixel's source (cv2.undistortPoints) on the film, no pixel
unfilled; (l) distortion k = 0: no overscan, the same bytes as without a lens.

usage: test_composite.py SYNTHPIPE WORKDIR SOURCE_DIR [TEST...]
"""

import glob
import json
import math
import os
import re
import shutil
import subprocess
import sys
import unittest

os.environ.setdefault("OPENCV_IO_ENABLE_OPENEXR", "1")
import cv2  # noqa: E402
import numpy as np  # noqa: E402

CLI = WORK = SRC = None
W, H = 160, 120
FX = FY = 150.0
CX, CY = 80.0, 60.0

FILES = {
    "database.xml": '<database format="1" name="composite-test">\n'
                    '  <class name="car" id="6"/>\n  <class name="box" id="9"/>\n</database>\n',
    "materials/red.xml": '<material id="red" kind="universal" tags="red">'
                         '<base_color value="0.7 0.2 0.1"/><roughness value="0.5"/></material>\n',
    "models/box.xml": '<model id="box" class="box"><primitive shape="cube" size="1"/>'
                      '<slot name="surface" material="red"/></model>\n',
    "environments/city.xml": '<environment id="city" name="City" file="hdri/city.exr" '
                             'intensity="1" tags="day"/>\n',
}

SCENARIO = """<scenario format="1" name="comp">
  <sampling samples="1" seed="3" sequence="sobol-owen"/>
  <image width="%d" height="%d" spp="%d" max_bounces="4"/>
  <environment ids="city"/>
  <ground mode="catcher" size="40"/>
  <camera><azimuth><fixed value="200"/></azimuth><elevation><fixed value="25"/></elevation>
    <distance><fixed value="6"/></distance>
    <intrinsics fx="%g" fy="%g" cx="%g" cy="%g"/></camera>
  <object name="box"><model ids="box"/><x><fixed value="0.3"/></x><z><fixed value="0.5"/></z>
    <yaw><fixed value="30"/></yaw></object>
</scenario>
"""

KITTI_LABELS = ("Car 0.00 1 -1.57 10.00 70.00 40.00 95.00 1.50 1.60 3.90 -4.00 1.60 12.00 -1.50\n"
                "DontCare -1 -1 -10 120.00 20.00 140.00 30.00 -1 -1 -1 -1000 -1000 -1000 -10\n")


def run(args, check=True):
    return subprocess.run([CLI] + args, check=check, capture_output=True, text=True)


def render(scene_text, name, extra=(), scene_dir=None):
    """Render one hand-made scene file; returns (process, output folder)."""
    d = os.path.join(WORK, name)
    shutil.rmtree(d, ignore_errors=True)
    os.makedirs(d)
    sd = os.path.join(WORK, scene_dir) if scene_dir else d
    os.makedirs(sd, exist_ok=True)
    path = os.path.join(sd, "scene_00000000.xml")
    with open(path, "w", encoding="utf-8") as f:
        f.write(scene_text)
    out = os.path.join(d, "out")
    p = run(["render", path, "--db", DB, "--out", out, "--quiet"] + list(extra), check=False)
    return p, out


def srgb_to_linear(v):
    v = v.astype(np.float64) / 255.0
    return np.where(v <= 0.04045, v / 12.92, ((v + 0.055) / 1.055) ** 2.4)


def read_png_linear(path):
    return srgb_to_linear(cv2.imread(path, cv2.IMREAD_COLOR)[:, :, ::-1])


def exr_channels(path, names):
    """Channels of a synthpipe EXR through oiiotool (a plain float RGB EXR)."""
    tmp = path + ".plain.exr"
    spec = ",".join("%s=%s" % (k, v) for k, v in zip("RGB"[:len(names)], names))
    subprocess.run(["oiiotool", path, "--ch", spec, "-d", "float", "-o", tmp], check=True)
    img = cv2.imread(tmp, cv2.IMREAD_UNCHANGED)
    os.remove(tmp)
    if img.ndim == 3:
        img = img[:, :, ::-1]
        if len(names) == 1:
            img = img[:, :, 0]
    return img.astype(np.float64)


def ids(path):
    return cv2.imread(path, cv2.IMREAD_UNCHANGED).astype(np.int64)


def strip_objects(text):
    return re.sub(r"\s*<object .*?</object>", "", text, flags=re.S)


def strip_ground(text):
    return re.sub(r"\s*<ground [^>]*/>", "", text)


def with_background(text, **attrs):
    a = {"id": "photo", "image": "backgrounds/photo.exr", "width": str(W), "height": str(H)}
    a.update(attrs)
    el = "<background " + " ".join('%s="%s"' % (k, v) for k, v in a.items() if v is not None) + "/>"
    return re.sub(r'(<ground [^>]*/>)', r"\1\n  " + el, text, count=1)


def rel_mad(a, b, mask):
    return float(np.abs(a - b)[mask].mean() / np.abs(b)[mask].mean())


def parse_kitti(path):
    """KITTI's label format (devkit readme): 15 fields per object."""
    rows = []
    with open(path, encoding="utf-8") as f:
        for line in f:
            v = line.split()
            assert len(v) == 15, line
            rows.append({"type": v[0], "truncated": float(v[1]), "occluded": int(v[2]),
                         "alpha": float(v[3]), "box": [float(x) for x in v[4:8]],
                         "dimensions": [float(x) for x in v[8:11]],
                         "location": [float(x) for x in v[11:14]],
                         "rotation_y": float(v[14])})
    return rows


def rle_decode(seg):
    h, w = seg["size"]
    flat = np.zeros(h * w, np.uint8)
    pos, val = 0, 0
    for c in seg["counts"]:
        flat[pos:pos + c] = val
        pos += c
        val ^= 1
    return flat.reshape(w, h).T


def setUpModule():
    global DB, BASE, FULL, PHOTO_DIR, FULL_DIR
    DB = os.path.join(WORK, "db")
    shutil.rmtree(WORK, ignore_errors=True)
    for rel, text in FILES.items():
        path = os.path.join(DB, rel)
        os.makedirs(os.path.dirname(path), exist_ok=True)
        with open(path, "w", encoding="utf-8") as f:
            f.write(text)
    os.makedirs(os.path.join(DB, "hdri"))
    os.makedirs(os.path.join(DB, "backgrounds"))
    shutil.copy(os.path.join(SRC, "materials_db", "hdri", "city.exr"), os.path.join(DB, "hdri"))
    with open(os.path.join(DB, "backgrounds", "photo.txt"), "w", encoding="utf-8") as f:
        f.write(KITTI_LABELS)
    scenario = os.path.join(WORK, "comp.xml")
    with open(scenario, "w", encoding="utf-8") as f:
        f.write(SCENARIO % (W, H, 64, FX, FY, CX, CY))
    run(["sample", scenario, "--db", DB, "--out", os.path.join(WORK, "sampled"), "--quiet"])
    with open(os.path.join(WORK, "sampled", "scene_00000000.xml"), encoding="utf-8") as f:
        BASE = f.read()
    # the photo: the HDRI seen through K, nothing else
    p, PHOTO_DIR = render(strip_ground(strip_objects(BASE)), "photo")
    assert p.returncode == 0, p.stderr
    rgb = exr_channels(os.path.join(PHOTO_DIR, "scene_00000000.exr"),
                       ["ViewLayer.Combined.R", "ViewLayer.Combined.G", "ViewLayer.Combined.B"])
    cv2.imwrite(os.path.join(DB, "backgrounds", "photo.exr"), rgb[:, :, ::-1].astype(np.float32))
    shutil.copy(os.path.join(PHOTO_DIR, "scene_00000000.png"),
                os.path.join(DB, "backgrounds", "photo.png"))
    p, FULL_DIR = render(BASE, "full")
    assert p.returncode == 0, p.stderr


class Composite(unittest.TestCase):
    def full(self):
        exr = os.path.join(FULL_DIR, "scene_00000000.exr")
        rgb = exr_channels(exr, ["ViewLayer.Combined.R", "ViewLayer.Combined.G",
                                 "ViewLayer.Combined.B"])
        alpha = exr_channels(exr, ["ViewLayer.Combined.A"])
        shadow = exr_channels(exr, ["ViewLayer.Shadow Catcher.R", "ViewLayer.Shadow Catcher.G",
                                    "ViewLayer.Shadow Catcher.B"])
        return rgb, alpha, shadow

    def test_a_acceptance(self):
        rgb, alpha, shadow = self.full()
        touched = (alpha > 0) | (np.abs(shadow - 1).max(axis=2) > 0.02)
        region = np.repeat(touched[:, :, None], 3, axis=2)
        self.assertGreater(region[:, :, 0].sum(), 400)   # the cube and its shadow
        self.assertGreater((shadow.min(axis=2) < 0.9).sum(), 50)  # a real shadow
        for image in ("backgrounds/photo.exr", "backgrounds/photo.png"):
            p, out = render(with_background(BASE, image=image), "acc_" + image[-3:])
            self.assertEqual(p.returncode, 0, p.stderr)
            # linear: the composite EXR against the full render's EXR
            comp = exr_channels(os.path.join(out, "scene_00000000_composite.exr"),
                                ["ViewLayer.Composite.R", "ViewLayer.Composite.G",
                                 "ViewLayer.Composite.B"])
            m = rel_mad(comp, rgb, region)
            # the pictures (8-bit sRGB)
            pic = read_png_linear(os.path.join(out, "scene_00000000.png"))
            ref = read_png_linear(os.path.join(FULL_DIR, "scene_00000000.png"))
            m_png = rel_mad(pic, ref, region)
            print("composite vs full render, %s photo: rel_mad %.5f linear, %.5f of the "
                  "8-bit pictures, on %d pixels (cube and shadow)"
                  % (image[-3:], m, m_png, region[:, :, 0].sum()))
            self.assertLess(m, 0.03)
            self.assertLess(m_png, 0.03)
            # away from the cube and its shadow the picture is the full
            # render's (the photo times the faint light the cube sends onto
            # the catcher everywhere)
            far = cv2.dilate(touched.astype(np.uint8), np.ones((5, 5), np.uint8)) == 0
            codes = [cv2.imread(os.path.join(d, "scene_00000000.png")).astype(int)
                     for d in (out, FULL_DIR)]
            self.assertLessEqual(np.abs(codes[0] - codes[1])[far].max(), 1)
            with open(os.path.join(out, "scene_00000000.json"), encoding="utf-8") as f:
                js = json.load(f)
            self.assertEqual(js["background"]["image"], image)
            self.assertEqual(js["image"]["kitti_labels"], "scene_00000000_kitti.txt")

    def test_b_occlusion_by_depth(self):
        # a real wall 3 m from the camera over the left half; nothing known elsewhere
        depth = np.zeros((H, W), np.float32)
        depth[:, :W // 2 + 7] = 3.0
        cv2.imwrite(os.path.join(DB, "backgrounds", "depth.exr"), depth)
        p, out = render(with_background(BASE, depth="backgrounds/depth.exr"), "occl")
        self.assertEqual(p.returncode, 0, p.stderr)
        full_inst = ids(os.path.join(FULL_DIR, "scene_00000000_instance.png"))
        inst = ids(os.path.join(out, "scene_00000000_instance.png"))
        left = np.zeros((H, W), bool)
        left[:, :W // 2 + 7] = True
        self.assertGreater((full_inst[left] == 1).sum(), 50)
        self.assertGreater((full_inst[~left] == 1).sum(), 50)
        np.testing.assert_array_equal(inst == 1, (full_inst == 1) & ~left)
        comp = read_png_linear(os.path.join(out, "scene_00000000.png"))
        photo = read_png_linear(os.path.join(DB, "backgrounds", "photo.png"))
        # behind the wall: the photo itself (no cube, no shadow)
        self.assertLess(np.abs(comp - photo)[left].max(), 1.5 / 255)
        with open(os.path.join(out, "scene_00000000.json"), encoding="utf-8") as f:
            js = json.load(f)
        o = js["objects"][0]
        self.assertEqual(o["pixels"], int((inst == 1).sum()))
        self.assertEqual(js["background"]["hidden_pixels"], int(((full_inst == 1) & left).sum()))
        with open(os.path.join(FULL_DIR, "scene_00000000.json"), encoding="utf-8") as f:
            amodal = json.load(f)["objects"][0]["amodal_pixels"]
        self.assertEqual(o["amodal_pixels"], amodal)
        self.assertAlmostEqual(o["occlusion"], 1 - o["pixels"] / amodal, places=12)
        ys, xs = np.nonzero(inst == 1)
        self.assertEqual(o["bbox"], [int(xs.min()), int(ys.min()), int(xs.max() - xs.min() + 1),
                                     int(ys.max() - ys.min() + 1)])

    def test_c_labels(self):
        p, out = render(with_background(BASE, labels="kitti", labels_file="backgrounds/photo.txt"),
                        "labels")
        self.assertEqual(p.returncode, 0, p.stderr)
        with open(os.path.join(out, "coco_instances.json"), encoding="utf-8") as f:
            coco = json.load(f)
        inst = ids(os.path.join(out, "scene_00000000_instance.png"))
        ours = [a for a in coco["annotations"] if a.get("source") != "photo"]
        photo = [a for a in coco["annotations"] if a.get("source") == "photo"]
        self.assertEqual(len(ours), 1)
        mask = rle_decode(ours[0]["segmentation"])
        np.testing.assert_array_equal(mask.astype(bool), inst == 1)
        ys, xs = np.nonzero(mask)
        self.assertEqual(ours[0]["bbox"], [int(xs.min()), int(ys.min()),
                                           int(xs.max() - xs.min() + 1), int(ys.max() - ys.min() + 1)])
        self.assertEqual(ours[0]["category_id"], 9)
        # the photo's Car (class car, id 6); DontCare has no class: left out
        self.assertEqual(len(photo), 1)
        self.assertEqual(photo[0]["category_id"], 6)
        self.assertEqual(photo[0]["bbox"], [10, 70, 31, 26])
        rows = parse_kitti(os.path.join(out, "scene_00000000_kitti.txt"))
        self.assertEqual([r["type"] for r in rows], ["box", "Car", "DontCare"])
        box = rows[0]
        # the 2-D box: KITTI's convention, the first and last pixel centres
        self.assertEqual(box["box"], [xs.min(), ys.min(), xs.max(), ys.max()])
        # the 3-D box from the scene: a unit cube at (0.3, 0, 0.5) yawed 30 degrees
        self.assertEqual(box["dimensions"], [1.0, 1.0, 1.0])
        cam = np.array([float(v) for v in re.search(r"<matrix>(.*?)</matrix>", BASE).group(1)
                        .split()]).reshape(4, 4)
        w2c = np.linalg.inv(cam)
        flip = np.diag([1.0, -1.0, -1.0])   # ours: y up, -z forward; KITTI: y down, z forward
        bottom = flip @ (w2c @ np.array([0.3, 0, 0, 1]))[:3]
        np.testing.assert_allclose(box["location"], bottom, atol=0.006)
        fwd = flip @ (w2c[:3, :3] @ np.array([math.cos(math.radians(30)),
                                              math.sin(math.radians(30)), 0]))
        ry = math.atan2(-fwd[2], fwd[0])
        self.assertAlmostEqual(box["rotation_y"], ry, delta=0.006)
        alpha = (ry - math.atan2(bottom[0], bottom[2]) + math.pi) % (2 * math.pi) - math.pi
        self.assertAlmostEqual(box["alpha"], alpha, delta=0.006)
        self.assertEqual(rows[1]["box"], [10.0, 70.0, 40.0, 95.0])
        with open(os.path.join(out, "scene_00000000.json"), encoding="utf-8") as f:
            js = json.load(f)
        self.assertEqual([o["type"] for o in js["background"]["photo_objects"]], ["Car", "DontCare"])

    def test_d_distortion(self):
        dist = (-0.25, 0.05, 0.001, -0.002, 0.0)
        p, out = render(with_background(BASE, distortion=" ".join(map(str, dist))), "dist")
        self.assertEqual(p.returncode, 0, p.stderr)
        pin = ids(os.path.join(FULL_DIR, "scene_00000000_instance.png")) == 1
        warped = ids(os.path.join(out, "scene_00000000_instance.png")) == 1
        # every pinhole pixel centre of the cube, as a 3-D point on the ray,
        # through OpenCV's lens (OpenCV: centres at integers)
        ys, xs = np.nonzero(pin)
        pts = np.stack([(xs + 0.5 - CX) / FX, (ys + 0.5 - CY) / FY, np.ones_like(xs, float)], 1)
        K = np.array([[FX, 0, CX - 0.5], [0, FY, CY - 0.5], [0, 0, 1]])
        proj, _ = cv2.projectPoints(pts.reshape(-1, 1, 3), np.zeros(3), np.zeros(3), K,
                                    np.array(dist))
        proj = proj.reshape(-1, 2)
        cx_cv, cy_cv = proj.mean(axis=0)
        wy, wx = np.nonzero(warped)
        print("distortion: mask centroid %.3f %.3f, cv2.projectPoints %.3f %.3f"
              % (wx.mean(), wy.mean(), cx_cv, cy_cv))
        self.assertLess(abs(wx.mean() - cx_cv), 0.5)
        self.assertLess(abs(wy.mean() - cy_cv), 0.5)
        self.assertLess(abs(int(warped.sum()) - len(xs) * self.area_scale(proj, pin)), 0.08 * len(xs))

    def test_k_lens_overscan(self):
        # a thin box just outside the pinhole frame's top-left corner, which
        # the barrel lens brings into the picture: the composite frame is
        # rendered with the overscan of the lens (docs/post.md#overscan)
        dist = (-0.3, 0.05, 0.001, -0.001, 0.0)
        cam = np.array([float(v) for v in re.search(r"<matrix>(.*?)</matrix>", BASE).group(1)
                        .split()]).reshape(4, 4)
        u0, v0, d, s, sz = -6.0, -5.0, 5.0, 0.25, 0.05   # pinhole pixel of its centre, depth
        centre = np.array([(u0 - CX) * d / FX, -(v0 - CY) * d / FY, -d])   # camera space
        xf = cam @ np.array([[1, 0, 0, centre[0]], [0, 1, 0, centre[1]], [0, 0, 1, centre[2]],
                             [0, 0, 0, 1]]) @ np.diag([s, s, sz, 1])
        text = re.sub(r"<transform>.*?</transform>",
                      "<transform>%s</transform>" % " ".join(repr(float(v)) for v in xf.ravel()),
                      BASE, count=1)
        text = with_background(text, distortion=" ".join(map(str, dist)), labels="kitti",
                               labels_file="backgrounds/photo.txt")
        p, out = render(text, "lens_overscan")
        self.assertEqual(p.returncode, 0, p.stderr)
        # OpenCV's camera (y down, z forward; pixel centres at integers)
        corners = np.array([[a * 0.5, b * 0.5, c * 0.5, 1] for a in (-1, 1) for b in (-1, 1)
                            for c in (-1, 1)])
        cam_pts = (np.linalg.inv(cam) @ xf @ corners.T).T[:, :3]
        cv_pts = np.stack([cam_pts[:, 0], -cam_pts[:, 1], -cam_pts[:, 2]], 1)
        K = np.array([[FX, 0, CX - 0.5], [0, FY, CY - 0.5], [0, 0, 1]])

        def project(pts, coeffs):
            q, _ = cv2.projectPoints(pts.reshape(-1, 1, 3), np.zeros(3), np.zeros(3), K,
                                     np.array(coeffs, float))
            return q.reshape(-1, 2) + 0.5   # synthpipe's pixel convention

        pin = project(cv_pts, (0, 0, 0, 0, 0))
        lens = project(cv_pts, dist)
        mid = project(np.array([[centre[0], -centre[1], -centre[2]]]), dist)[0]
        # wholly outside the pinhole frame, wholly inside the distorted picture
        self.assertTrue((pin.max(axis=0) < 0).all(), pin)
        self.assertTrue((lens.min(axis=0) > 0).all() and (lens.max(axis=0) < [W, H]).all(), lens)
        with open(os.path.join(out, "scene_00000000.json"), encoding="utf-8") as f:
            js = json.load(f)
        os_ = js["image"]["overscan"]
        margins = [os_[k] for k in ("left", "top", "right", "bottom")]
        self.assertEqual(os_["needed"], margins)
        self.assertEqual([os_["render_width"], os_["render_height"]],
                         [W + margins[0] + margins[2], H + margins[1] + margins[3]])
        # every picture pixel's source (cv2.undistortPoints) lies on the film
        gx, gy = np.meshgrid(np.arange(W, dtype=float), np.arange(H, dtype=float))
        src = cv2.undistortPointsIter(np.stack([gx.ravel(), gy.ravel()], 1).reshape(-1, 1, 2),
                                      K, np.array(dist), None, K,
                                      (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 100,
                                       1e-12)).reshape(-1, 2) + 0.5
        self.assertGreaterEqual(src[:, 0].min(), -margins[0])
        self.assertGreaterEqual(src[:, 1].min(), -margins[1])
        self.assertLessEqual(src[:, 0].max(), W + margins[2])
        self.assertLessEqual(src[:, 1].max(), H + margins[3])
        self.assertLess(src[:, 0].min(), 0)   # the lens does need the margins
        # ... and no pixel of the picture is unfilled: the warped depth pass
        # is inf where nothing was hit, 0 only where the warp found no source
        depth = exr_channels(os.path.join(out, "scene_00000000_post.exr"), ["ViewLayer.Depth.Z"])
        self.assertEqual(int((depth == 0).sum()), 0)
        # the box where OpenCV puts it: its mask against the convex hull of
        # its projected corners (the lens bends its edges by < 0.05 px here)
        inst = ids(os.path.join(out, "scene_00000000_instance.png"))
        mask = inst == 1
        ys, xs = np.nonzero(mask)
        self.assertGreater(len(xs), 20)
        hull = cv2.convexHull(lens.astype(np.float32))
        sd = np.array([[cv2.pointPolygonTest(hull, (x + 0.5, y + 0.5), True) for x in range(W)]
                       for y in range(H)])
        self.assertTrue((sd[mask] > -1).all(), sd[mask].min())    # within a pixel of the hull
        self.assertTrue(mask[sd > 1].all())                       # the hull's inside: covered
        box = [int(xs.min()), int(ys.min()), int(xs.max() - xs.min() + 1),
               int(ys.max() - ys.min() + 1)]
        lo, hi = lens.min(axis=0), lens.max(axis=0)
        for got, want in zip((box[0], box[1], box[0] + box[2], box[1] + box[3]),
                             (lo[0], lo[1], hi[0], hi[1])):
            self.assertLessEqual(abs(got - want), 1.0, (box, lo, hi))
        print("lens overscan: margins %s; box mask %s, OpenCV corners %s .. %s; centroid "
              "%.2f %.2f, OpenCV centre %.2f %.2f; %d pixels"
              % (margins, box, np.round(lo, 2), np.round(hi, 2), xs.mean() + 0.5,
                 ys.mean() + 0.5, mid[0], mid[1], len(xs)))
        self.assertLess(abs(xs.mean() + 0.5 - mid[0]), 1.0)
        self.assertLess(abs(ys.mean() + 0.5 - mid[1]), 1.0)
        # its labels: the JSON, COCO and KITTI describe that mask
        o = js["objects"][0]
        self.assertEqual(o["pixels"], len(xs))
        self.assertEqual(o["bbox"], box)
        self.assertEqual(o["truncation"], 0)   # whole inside the picture through the lens
        with open(os.path.join(out, "coco_instances.json"), encoding="utf-8") as f:
            ann = [a for a in json.load(f)["annotations"] if a.get("source") != "photo"]
        self.assertEqual(len(ann), 1)
        np.testing.assert_array_equal(rle_decode(ann[0]["segmentation"]).astype(bool), mask)
        self.assertEqual(ann[0]["bbox"], box)
        self.assertEqual(ann[0]["area"], len(xs))
        rows = parse_kitti(os.path.join(out, "scene_00000000_kitti.txt"))
        self.assertEqual(rows[0]["type"], "box")
        self.assertEqual(rows[0]["box"], [xs.min(), ys.min(), xs.max(), ys.max()])
        # the composite's layers are the picture's size
        comp = exr_channels(os.path.join(out, "scene_00000000_composite.exr"),
                            ["ViewLayer.Objects.A"])
        self.assertEqual(comp.shape, (H, W))
        self.assertGreater(comp[mask].min(), 0)

    def test_l_lens_zero(self):
        # k = 0: no overscan, the same picture and labels as without a lens
        depth = np.zeros((H, W), np.float32)
        depth[:, :W // 2 + 4] = 3.0
        cv2.imwrite(os.path.join(DB, "backgrounds", "depth_l.exr"), depth)
        outs = []
        for name, dist in (("lens0", "0 0 0 0 0"), ("lens_none", None)):
            p, out = render(with_background(BASE, distortion=dist, depth="backgrounds/depth_l.exr"),
                            name)
            self.assertEqual(p.returncode, 0, p.stderr)
            outs.append(out)
            with open(os.path.join(out, "scene_00000000.json"), encoding="utf-8") as f:
                self.assertNotIn("overscan", json.load(f)["image"])
        for n in ("scene_00000000.png", "scene_00000000_instance.png", "scene_00000000_class.png",
                  "scene_00000000_composite.exr", "scene_00000000_post.exr",
                  "scene_00000000_kitti.txt", "coco_instances.json"):
            # (the render EXR differs only in the scene's render key: another scene file)
            with open(os.path.join(outs[0], n), "rb") as a, open(os.path.join(outs[1], n), "rb") as b:
                self.assertEqual(a.read(), b.read(), n)

    def area_scale(self, proj, pin):
        # the lens changes the area; compare against the projected points'
        # occupied pixels instead of a formula
        cells = {(int(math.floor(u + 0.5)), int(math.floor(v + 0.5))) for u, v in proj}
        return len(cells) / pin.sum()

    def test_e_bad_backgrounds(self):
        wrong = np.zeros((H + 2, W, 3), np.float32)
        cv2.imwrite(os.path.join(DB, "backgrounds", "big.exr"), wrong)
        cv2.imwrite(os.path.join(DB, "backgrounds", "depth_big.exr"), np.ones((H, W + 4), np.float32))
        cases = [
            (with_background(BASE, image="backgrounds/missing.png"), "does not exist"),
            (with_background(BASE, depth="backgrounds/depth_big.exr"),
             "is %dx%d pixels, the scene's image is %dx%d" % (W + 4, H, W, H)),
            (with_background(BASE, image="backgrounds/big.exr"),
             "is %dx%d pixels, the scene's image is %dx%d" % (W, H + 2, W, H)),
            (with_background(BASE, width=str(W * 2)), "the photo is %dx%d pixels" % (2 * W, H)),
            (with_background(BASE, image="../outside.png"), "<background image=\"../outside.png\">"),
        ]
        for i, (text, msg) in enumerate(cases):
            p, out = render(text, "bad%d" % i)
            self.assertEqual(p.returncode, 2, p.stderr)
            line = text[:text.index("<background")].count("\n") + 1
            self.assertIn("scene_00000000.xml:%d: " % line, p.stderr)
            self.assertIn(msg, p.stderr)
            left = [n for n in os.listdir(out) if not n.startswith(".")] if os.path.isdir(out) else []
            self.assertEqual(left, [], p.stderr)

    def test_f_threads(self):
        text = with_background(BASE, depth="backgrounds/depth.exr", labels="kitti",
                               labels_file="backgrounds/photo.txt", distortion="-0.1 0 0 0 0",
                               colour_match="statistics")
        depth = np.zeros((H, W), np.float32)
        depth[:, :W // 2] = 3.0
        cv2.imwrite(os.path.join(DB, "backgrounds", "depth2.exr"), depth)
        text = text.replace("backgrounds/depth.exr", "backgrounds/depth2.exr")
        outs = []
        for t in ("1", "2"):
            p, out = render(text, "threads" + t, ["--threads", t], scene_dir="threads_scene")
            self.assertEqual(p.returncode, 0, p.stderr)
            outs.append(out)
        names = sorted(n for n in os.listdir(outs[0]) if not n.startswith("."))
        self.assertIn("scene_00000000_kitti.txt", names)
        self.assertEqual(names, sorted(n for n in os.listdir(outs[1]) if not n.startswith(".")))
        for n in names:
            with open(os.path.join(outs[0], n), "rb") as a, open(os.path.join(outs[1], n), "rb") as b:
                self.assertEqual(a.read(), b.read(), n)

    def test_g_colour_match(self):
        p, out = render(with_background(BASE, colour_match="statistics"), "match")
        self.assertEqual(p.returncode, 0, p.stderr)
        with open(os.path.join(out, "scene_00000000.json"), encoding="utf-8") as f:
            st = json.load(f)["background"]["colour_statistics"]
        # the photo's ring statistics recomputed here, from the photo itself
        inst = ids(os.path.join(out, "scene_00000000_instance.png")) == 1
        photo = exr_channels(os.path.join(DB, "backgrounds", "photo.exr"), ["R", "G", "B"])
        alpha = self.full()[1]
        ys, xs = np.nonzero(inst & (alpha >= 0.5))
        mx, my = (xs.max() - xs.min() + 1) // 2, (ys.max() - ys.min() + 1) // 2
        box = np.zeros_like(inst)
        box[max(ys.min() - my, 0):ys.max() + my + 1, max(xs.min() - mx, 0):xs.max() + mx + 1] = True
        ring = box & ~inst & (alpha == 0)
        lab = to_lab(photo[ring])
        np.testing.assert_allclose(st["photo"][:3], lab.mean(axis=0), rtol=1e-4, atol=1e-5)
        np.testing.assert_allclose(st["photo"][3:], lab.std(axis=0), rtol=1e-3, atol=1e-5)
        # after the transfer the cube's pixels have the ring's statistics
        comp = read_png_linear(os.path.join(out, "scene_00000000.png"))
        inner = inst & (alpha >= 0.999)
        got = to_lab(comp[inner])
        print("colour match: cube mean l alpha beta %s, photo ring %s"
              % (np.round(got.mean(axis=0), 3), np.round(lab.mean(axis=0), 3)))
        np.testing.assert_allclose(got.mean(axis=0), lab.mean(axis=0), atol=0.03)

    def test_h_hook(self):
        script = os.path.join(WORK, "hook.py")
        with open(script, "w", encoding="utf-8") as f:
            f.write("import sys, cv2\n"
                    "img = cv2.imread(sys.argv[1]); mask = cv2.imread(sys.argv[2], 0)\n"
                    "assert img.shape[:2] == mask.shape\n"
                    "img[mask > 0] = (255, 0, 0)\n"          # blue in OpenCV's BGR
                    "cv2.imwrite(sys.argv[3], img)\n")
        text = with_background(BASE)
        p0, plain = render(text, "nohook")
        self.assertEqual(p0.returncode, 0, p0.stderr)
        p, out = render(text, "hook", ["--composite-hook", "/usr/bin/python3 " + script])
        self.assertEqual(p.returncode, 0, p.stderr)
        a = cv2.imread(os.path.join(plain, "scene_00000000.png"))
        b = cv2.imread(os.path.join(out, "scene_00000000.png"))
        mask = ids(os.path.join(out, "scene_00000000_instance.png")) > 0
        self.assertTrue((b[mask] == (255, 0, 0)).all())
        np.testing.assert_array_equal(a[~mask], b[~mask])
        with open(os.path.join(out, "scene_00000000.json"), encoding="utf-8") as f:
            self.assertTrue(json.load(f)["background"]["hook"])
        # a failing hook, a hook writing another size: exit 2, said, nothing written
        bad = os.path.join(WORK, "bad_hook.py")
        with open(bad, "w", encoding="utf-8") as f:
            f.write("import sys, cv2, numpy\n"
                    "if sys.argv[1:] and 'fail' in sys.argv[0]: sys.exit(3)\n"
                    "cv2.imwrite(sys.argv[3], numpy.zeros((5, 7, 3), numpy.uint8))\n")
        p, out = render(text, "hook_size", ["--composite-hook", "/usr/bin/python3 " + bad])
        self.assertEqual(p.returncode, 2, p.stderr)
        self.assertIn("its output is 7x5 pixels, the image %dx%d" % (W, H), p.stderr)
        self.assertFalse(os.path.exists(os.path.join(out, "scene_00000000.png")))
        p, out = render(text, "hook_fail", ["--composite-hook", "false"])
        self.assertEqual(p.returncode, 2, p.stderr)
        self.assertIn("composite hook 'false' exited with status 1", p.stderr)
        self.assertFalse(os.path.exists(os.path.join(out, "scene_00000000.png")))


    def test_i_coco_labels(self):
        inst = ids(os.path.join(FULL_DIR, "scene_00000000_instance.png"))
        cube = inst > 0
        ys, xs = np.nonzero(cube)
        cx, cy = int(xs.mean()), int(ys.mean())
        # A: a polygon (a non-convex pentagon) over the cube's right half and beyond
        poly = [cx + 0.3, cy - 20.7, cx + 45.2, cy - 15.1, cx + 30.6, cy + 2.4,
                cx + 44.9, cy + 22.2, cx - 0.4, cy + 18.8]
        mask_a = polygon_mask([poly], H, W)
        # B: RLE (compressed string) in a corner the cube does not reach
        mask_b = np.zeros((H, W), np.uint8)
        mask_b[3:14, 2:19] = 1
        mask_b[5:8, 6:9] = 0
        self.assertFalse((mask_b.astype(bool) & cube).any())
        # C: RLE (uncompressed counts), partly under the cube; D: a class the
        # database lacks (left out)
        mask_c = np.zeros((H, W), np.uint8)
        mask_c[cy - 3:cy + 4, max(int(xs.min()) - 8, 0):cx] = 1
        coco = {"images": [{"id": 4, "file_name": "other.png", "width": W, "height": H},
                           {"id": 7, "file_name": "photo.exr", "width": W, "height": H}],
                "categories": [{"id": 1, "name": "Car"}, {"id": 2, "name": "tree"}],
                "annotations": [
                    {"id": 11, "image_id": 7, "category_id": 1, "bbox": box_of(mask_a),
                     "area": 999.5, "iscrowd": 0, "segmentation": [poly]},
                    {"id": 12, "image_id": 7, "category_id": 1, "bbox": box_of(mask_b),
                     "area": float(mask_b.sum()), "iscrowd": 1,
                     "segmentation": {"size": [H, W], "counts": rle_compress(mask_b)}},
                    {"id": 13, "image_id": 7, "category_id": 1, "bbox": box_of(mask_c),
                     "area": float(mask_c.sum()), "iscrowd": 1,
                     "segmentation": {"size": [H, W], "counts": rle_counts(mask_c)}},
                    {"id": 14, "image_id": 7, "category_id": 2, "bbox": [1, 1, 3, 3],
                     "area": 9, "iscrowd": 0, "segmentation": [[1, 1, 4, 1, 4, 4]]},
                    {"id": 15, "image_id": 4, "category_id": 1, "bbox": [1, 1, 3, 3],
                     "area": 9, "iscrowd": 0, "segmentation": [[1, 1, 4, 1, 4, 4]]}]}
        # our own decoder of the compressed string gives the mask back
        np.testing.assert_array_equal(rle_decode({"size": [H, W], "counts":
                                                  rle_decompress(rle_compress(mask_b))}), mask_b)
        with open(os.path.join(DB, "backgrounds", "photo_coco.json"), "w", encoding="utf-8") as f:
            json.dump(coco, f, indent=1)
        text = with_background(BASE, labels="coco", labels_file="backgrounds/photo_coco.json",
                               labels_image="photo.exr")
        p, out = render(text, "coco_labels")
        self.assertEqual(p.returncode, 0, p.stderr)
        with open(os.path.join(out, "coco_instances.json"), encoding="utf-8") as f:
            merged = json.load(f)
        inst = ids(os.path.join(out, "scene_00000000_instance.png"))
        ours = [a for a in merged["annotations"] if a.get("source") != "photo"]
        photo = {a["photo_id"]: a for a in merged["annotations"] if a.get("source") == "photo"}
        self.assertEqual(len(ours), 1)
        self.assertEqual(sorted(photo), [11, 12, 13])
        for pid, mask in ((11, mask_a), (12, mask_b), (13, mask_c)):
            a = photo[pid]
            visible = mask.astype(bool) & (inst == 0)
            self.assertEqual(a["category_id"], 6)
            self.assertEqual(a["area"], int(visible.sum()))
            self.assertEqual(a["photo_pixels"], int(mask.sum()))
            self.assertEqual(a["hidden_by_inserted"], int((mask.astype(bool) & (inst > 0)).sum()))
            np.testing.assert_array_equal(rle_decode(a["segmentation"]).astype(bool), visible)
            self.assertEqual(a["bbox"], box_of(visible))
            occ = 1 - visible.sum() / mask.sum()
            self.assertAlmostEqual(a["occlusion"], occ, places=12)
            self.assertEqual(a["kitti_occluded"], 0 if occ < 0.05 else 1 if occ < 0.5 else 2)
        self.assertGreater(photo[11]["hidden_by_inserted"], 50)   # the cube is in front of A
        self.assertGreater(photo[13]["hidden_by_inserted"], 0)
        # B: unchanged
        self.assertEqual(photo[12]["hidden_by_inserted"], 0)
        self.assertEqual(photo[12]["bbox"], box_of(mask_b))
        self.assertEqual(photo[12]["iscrowd"], 1)
        self.assertEqual(photo[11]["photo_area"], 999.5)
        rows = parse_kitti(os.path.join(out, "scene_00000000_kitti.txt"))
        self.assertEqual([r["type"] for r in rows], ["box", "car", "car", "car"])
        for r, pid, mask in zip(rows[1:], (11, 12, 13), (mask_a, mask_b, mask_c)):
            vy, vx = np.nonzero(mask.astype(bool) & (inst == 0))
            self.assertEqual(r["box"], [vx.min(), vy.min(), vx.max(), vy.max()])
            self.assertEqual(r["occluded"], photo[pid]["kitti_occluded"])
            self.assertEqual(r["dimensions"], [-1, -1, -1])
            self.assertEqual(r["location"], [-1000, -1000, -1000])
            self.assertEqual(r["rotation_y"], -10)
        with open(os.path.join(out, "scene_00000000.json"), encoding="utf-8") as f:
            js = json.load(f)
        self.assertEqual([o["coco_id"] for o in js["background"]["photo_objects"]], [11, 12, 13])
        # broken files: the COCO file named, exit 2, nothing written
        path = os.path.join(DB, "backgrounds", "broken.json")
        good = json.dumps(coco, indent=1)
        bad_rle = json.loads(good)
        bad_rle["annotations"][2]["segmentation"]["counts"][-1] += 1
        bad_poly = json.loads(good)
        bad_poly["annotations"][0]["segmentation"] = [[1, 2, 3]]
        half = good[:len(good) // 2]
        # the line of each problem: the "images" key; the photo's image entry
        images_line = good[:good.index('"images"')].count("\n") + 1
        entry = good.rindex("{", 0, good.index('"file_name": "photo.exr"'))
        entry_line = good[:entry].count("\n") + 1
        cases = [(half, "broken.json:%d: " % (half.count("\n") + 1), "not valid JSON"),
                 (json.dumps(bad_rle), "broken.json:1: ", "the RLE counts cover more than"),
                 (json.dumps(bad_poly), "broken.json:1: ", "at least 3 x, y pairs"),
                 (good.replace('"photo.exr"', '"x.exr"'), "broken.json:%d: " % images_line,
                  'no image has the file_name "photo.exr"'),
                 (good.replace('"width": %d' % W, '"width": 9'), "broken.json:%d: " % entry_line,
                  "is 9x%d" % H)]
        for i, (content, where, msg) in enumerate(cases):
            with open(path, "w", encoding="utf-8") as f:
                f.write(content)
            p, out = render(with_background(BASE, labels="coco", labels_file="backgrounds/broken.json",
                                            labels_image="photo.exr"), "coco_bad%d" % i)
            self.assertEqual(p.returncode, 2, p.stderr)
            self.assertIn(where, p.stderr)
            self.assertIn(msg, p.stderr)
            left = [n for n in os.listdir(out) if not n.startswith(".")] if os.path.isdir(out) else []
            self.assertEqual(left, [], p.stderr)

    def test_j_scenario_chain(self):
        """The whole chain: a database background (the photo, its K and pose,
        lit by the HDRI), a scenario <background> placing the cube on the
        photo's ground, `synthpipe sample` then `synthpipe render`: the scene
        carries the photo's camera and a catcher, and the composite equals the
        full render of the same scene within 3 % on the cube and its shadow."""
        pose = re.search(r"<matrix>([^<]*)</matrix>", BASE).group(1)
        with open(os.path.join(DB, "backgrounds", "photo.xml"), "w", encoding="utf-8") as f:
            f.write('<background id="photo" image="backgrounds/photo.exr" width="%d" height="%d">\n'
                    '  <camera convention="synthpipe" fx="%g" fy="%g" cx="%g" cy="%g"/>\n'
                    '  <pose matrix="%s"/>\n  <lighting environment="city"/>\n'
                    '</background>\n' % (W, H, FX, FY, CX, CY, pose))
        try:
            scenario = os.path.join(WORK, "chain.xml")
            with open(scenario, "w", encoding="utf-8") as f:
                f.write('<scenario format="1" name="chain">\n'
                        '  <sampling samples="1" seed="3" sequence="sobol-owen"/>\n'
                        '  <image spp="64" max_bounces="4"/>\n'
                        '  <background ids="photo"/>\n'
                        '  <object name="box"><model ids="box"/><x><fixed value="0.3"/></x>'
                        '<z><fixed value="0.5"/></z><yaw><fixed value="30"/></yaw></object>\n'
                        '</scenario>\n')
            out_s = os.path.join(WORK, "chain_sampled")
            shutil.rmtree(out_s, ignore_errors=True)
            p = run(["sample", scenario, "--db", DB, "--out", out_s, "--quiet"], check=False)
            self.assertEqual(p.returncode, 0, p.stderr)
            scene = os.path.join(out_s, "scene_00000000.xml")
            with open(scene, encoding="utf-8") as f:
                text = f.read()
            self.assertIn('projection="intrinsics" fx="%g" fy="%g" cx="%g" cy="%g"'
                          % (FX, FY, CX, CY), text)
            self.assertRegex(text, r'<ground mode="catcher"')
            self.assertRegex(text, r'<background id="photo" image="backgrounds/photo.exr"')
            self.assertRegex(text, r'<environment id="city"')
            out = os.path.join(WORK, "chain_out")
            shutil.rmtree(out, ignore_errors=True)
            p = run(["render", scene, "--db", DB, "--out", out, "--quiet"], check=False)
            self.assertEqual(p.returncode, 0, p.stderr)
            rgb, alpha, shadow = self.full()
            touched = (alpha > 0) | (np.abs(shadow - 1).max(axis=2) > 0.02)
            got = read_png_linear(os.path.join(out, "scene_00000000.png"))
            want = read_png_linear(os.path.join(FULL_DIR, "scene_00000000.png"))
            m = rel_mad(got, want, touched)
            print("scenario chain: composite vs full render rel_mad %.4f on %d pixels"
                  % (m, int(touched.sum())))
            self.assertGreater(touched.sum(), 200)
            self.assertLessEqual(m, 0.03)
            objs = parse_kitti(os.path.join(out, "scene_00000000_kitti.txt"))
            self.assertTrue(objs)
            inst = ids(os.path.join(out, "scene_00000000_instance.png"))
            ys, xs = np.nonzero(inst > 0)
            box = objs[0]["box"]
            self.assertLessEqual(abs(box[0] - xs.min()), 1.0)
            self.assertLessEqual(abs(box[2] - (xs.max() + 1)), 1.0)
            # `synthpipe run` of the same scenario: the same picture, the
            # composite's outputs recorded, and a second run keeps them
            out_r = os.path.join(WORK, "chain_run")
            shutil.rmtree(out_r, ignore_errors=True)
            p = run(["run", scenario, "--db", DB, "--out", out_r, "--quiet"], check=False)
            self.assertEqual(p.returncode, 0, p.stderr)
            frame = os.path.join(out_r, "all", "all+00000000")
            for suffix in ("_composite.exr", "_kitti.txt", ".json"):
                self.assertTrue(os.path.exists(frame + suffix), suffix)
            with open(frame + ".png", "rb") as a, \
                    open(os.path.join(out, "scene_00000000.png"), "rb") as b:
                self.assertEqual(a.read(), b.read())
            with open(os.path.join(out_r, "dataset.json"), encoding="utf-8") as f:
                files = json.dumps(json.load(f))
            self.assertIn("all+00000000_composite.exr", files)
            p = run(["run", scenario, "--db", DB, "--out", out_r], check=False)
            self.assertEqual(p.returncode, 0, p.stderr)
            self.assertIn("1 kept from before", p.stdout + p.stderr)
        finally:
            os.remove(os.path.join(DB, "backgrounds", "photo.xml"))


def polygon_mask(polys, h, w):
    """Pixels whose centre lies inside (even-odd rule) any of the polygons."""
    px, py = np.meshgrid(np.arange(w) + 0.5, np.arange(h) + 0.5)
    out = np.zeros((h, w), bool)
    for poly in polys:
        v = np.array(poly, float).reshape(-1, 2)
        inside = np.zeros((h, w), bool)
        for (x0, y0), (x1, y1) in zip(v, np.roll(v, -1, axis=0)):
            if y0 == y1:
                continue
            crosses = (y0 > py) != (y1 > py)
            xc = x0 + (py - y0) * (x1 - x0) / (y1 - y0)
            inside ^= crosses & (xc > px)
        out |= inside
    return out.astype(np.uint8)


def box_of(mask):
    ys, xs = np.nonzero(mask)
    return [int(xs.min()), int(ys.min()), int(xs.max() - xs.min() + 1), int(ys.max() - ys.min() + 1)]


def rle_counts(mask):
    flat = mask.T.reshape(-1).astype(np.uint8)
    counts, val, run = [], 0, 0
    for v in flat:
        if v != val:
            counts.append(run)
            run, val = 0, v
        run += 1
    counts.append(run)
    return counts


def rle_compress(mask):
    """COCO's compressed counts string (the LEB128-like encoding of pycocotools)."""
    cnts = rle_counts(mask)
    s = []
    for i, c in enumerate(cnts):
        x = c - cnts[i - 2] if i > 2 else c
        more = True
        while more:
            ch = x & 0x1f
            x >>= 5
            more = (x != -1) if ch & 0x10 else (x != 0)
            if more:
                ch |= 0x20
            s.append(chr(ch + 48))
    return "".join(s)


def rle_decompress(s):
    cnts, p = [], 0
    while p < len(s):
        x, k, more = 0, 0, True
        while more:
            c = ord(s[p]) - 48
            x |= (c & 0x1f) << (5 * k)
            more = c & 0x20
            p += 1
            k += 1
            if not more and c & 0x10:
                x |= -1 << (5 * k)
        if len(cnts) > 2:
            x += cnts[-2]
        cnts.append(x)
    return cnts


def to_lab(rgb):
    """Reinhard et al. 2001's l alpha beta of linear RGB rows."""
    m = np.array([[0.3811, 0.5783, 0.0402], [0.1967, 0.7244, 0.0782], [0.0241, 0.1288, 0.8444]])
    lms = np.log10(np.maximum(rgb @ m.T, 1e-6))
    t = np.array([[1, 1, 1], [1, 1, -2], [1, -1, 0]]) / np.sqrt([[3], [6], [2]])
    return lms @ t.T


if __name__ == "__main__":
    CLI, WORK, SRC = sys.argv[1], os.path.abspath(sys.argv[2]), sys.argv[3]
    unittest.main(argv=sys.argv[:1] + sys.argv[4:], verbosity=2)   # optional test names
