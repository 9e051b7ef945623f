# SPDX-License-Identifier: GPL-3.0-or-later
"""The amodal labels as written (docs/format-outputs.md#amodal-labels): a
small database and two scenarios (several boxes and balls that hide each
other and leave the frame; the same through a barrel lens) are sampled and
rendered with the synthpipe program; the per-frame JSON and the COCO file are
read with Python's json, the instance PNG with OpenCV, and every field is
checked against the masks: the visible count and box from the PNG, the
amodal count at least the visible one and its box around the visible box,
the fractions and the KITTI levels from the counts, COCO equal to the JSON;
COCO's amodal_segmentation (RLE, decoded here) holds the visible mask, has
the amodal area and box, and is the instance pass of the object rendered
alone (the scene rewritten with that object only).

usage: test_amodal_outputs.py SYNTHPIPE WORKDIR
"""

import glob
import json
import os
import shutil
import subprocess
import sys
import unittest
import xml.etree.ElementTree as ET

import cv2
import numpy as np

CLI = WORK = None

FILES = {
    "database.xml": '<database format="1" name="amodal-test">\n'
                    '  <class name="ball" id="3"/>\n  <class name="box" id="9"/>\n'
                    '  <class name="wall" id="7"/>\n</database>\n',
    "materials/white.xml": '<material id="white" kind="universal" tags="white">\n'
                           '  <base_color value="0.8 0.8 0.8"/><roughness value="1"/>\n'
                           '</material>\n',
    "models/ball.xml": '<model id="ball" class="ball"><primitive shape="sphere" size="1"/>\n'
                       '  <slot name="surface" material="white"/></model>\n',
    "models/box.xml": '<model id="box" class="box"><primitive shape="cube" size="1"/>\n'
                      '  <slot name="surface" material="white"/></model>\n',
}

OBJECTS = "".join(
    '  <object name="%s%d"><model ids="%s"/>'
    '<x><uniform min="-2.5" max="2.5"/></x><y><uniform min="-2" max="2"/></y>'
    '<z><uniform min="0" max="1.5"/></z><yaw><uniform min="0" max="360"/></yaw></object>\n'
    % (kind, i, kind) for i in range(3) for kind in ("box", "ball"))

SCENARIO = """<?xml version="1.0"?>
<scenario format="1" name="%s">
  <sampling samples="4" seed="5" sequence="sobol-owen"/>
  <image width="96" height="72" spp="2"/>
%s  <light name="sun" type="sun"/>
  <camera><distance><uniform min="4" max="7"/></distance>
    <elevation><uniform min="30" max="80"/></elevation>
    <azimuth><uniform min="0" max="360"/></azimuth><fov><fixed value="50"/></fov></camera>
%s</scenario>
"""

LENS = ('  <post name="lens" type="distortion" model="brown">'
        '<k1><fixed value="-0.3"/></k1><k2><fixed value="0.05"/></k2></post>\n')


def run(name, post):
    db = os.path.join(WORK, "db")
    for rel, text in FILES.items():
        path = os.path.join(db, rel)
        os.makedirs(os.path.dirname(path), exist_ok=True)
        with open(path, "w", encoding="utf-8") as f:
            f.write(text)
    scenario = os.path.join(WORK, name + ".xml")
    with open(scenario, "w", encoding="utf-8") as f:
        f.write(SCENARIO % (name, OBJECTS, post))
    scenes = os.path.join(WORK, name, "s")
    out = os.path.join(WORK, name, "r")
    subprocess.run([CLI, "sample", scenario, "--db", db, "--out", scenes, "--quiet"], check=True)
    files = sorted(glob.glob(os.path.join(scenes, "scene_*.xml")))
    assert len(files) == 4, files
    subprocess.run([CLI, "render"] + files + ["--db", db, "--out", out, "--quiet"], check=True)
    return out


def rle_decode(seg):
    h, w = seg["size"]
    flat = np.zeros(h * w, dtype=np.uint8)
    pos, value = 0, 0
    for run_length in seg["counts"]:
        flat[pos:pos + run_length] = value
        pos += run_length
        value ^= 1
    assert pos == h * w
    return flat.reshape(w, h).T   # column-major


class AmodalOutputs(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        if os.path.isdir(WORK):
            shutil.rmtree(WORK)
        os.makedirs(WORK)
        cls.outs = {"pinhole": run("pinhole", ""), "lens": run("lens", LENS)}

    def check(self, out):
        with open(os.path.join(out, "coco_instances.json"), encoding="utf-8") as f:
            coco = json.load(f)
        by_key = {(a["image_id"], a["instance"]): a for a in coco["annotations"]}
        totals = {"occluded": 0, "truncated": 0, "objects": 0}
        for js in sorted(glob.glob(os.path.join(out, "scene_*.json"))):
            with open(js, encoding="utf-8") as f:
                meta = json.load(f)
            inst = cv2.imread(js[:-5] + "_instance.png", cv2.IMREAD_UNCHANGED)
            self.assertEqual(inst.dtype, np.uint16)
            for o in meta["objects"]:
                mask = inst == o["instance"]
                visible = int(mask.sum())
                self.assertEqual(o["pixels"], visible)
                self.assertIn("amodal_pixels", o)      # every object has a class
                totals["objects"] += 1
                amodal = o["amodal_pixels"]
                self.assertGreaterEqual(amodal, visible)
                self.assertGreaterEqual(o["projection_pixels"], 0)
                if visible:
                    ys, xs = np.nonzero(mask)
                    self.assertEqual(o["bbox"], [int(xs.min()), int(ys.min()),
                                                 int(xs.max() - xs.min() + 1),
                                                 int(ys.max() - ys.min() + 1)])
                    ax, ay, aw, ah = o["amodal_bbox"]
                    x, y, w, h = o["bbox"]
                    self.assertTrue(ax <= x and ay <= y and ax + aw >= x + w and ay + ah >= y + h,
                                    (o["bbox"], o["amodal_bbox"]))
                if amodal:
                    self.assertEqual(o["occlusion"], 1 - visible / amodal)
                    self.assertLessEqual(o["amodal_bbox"][0] + o["amodal_bbox"][2],
                                         meta["image"]["width"])
                    self.assertLessEqual(o["amodal_bbox"][1] + o["amodal_bbox"][3],
                                         meta["image"]["height"])
                    occ = o["occlusion"]
                    self.assertEqual(o["kitti"]["occluded"],
                                     0 if occ < 0.05 else 1 if occ < 0.5 else 2)
                else:
                    self.assertIsNone(o["occlusion"])
                    self.assertEqual(o["amodal_bbox"], [0, 0, 0, 0])
                    self.assertEqual(o["kitti"]["occluded"], 3)
                if o["projection_pixels"]:
                    self.assertTrue(0 <= o["truncation"] <= 1)
                    self.assertEqual(o["kitti"]["truncated"], o["truncation"])
                else:
                    self.assertIsNone(o["truncation"])
                    self.assertEqual(o["kitti"]["truncated"], 1)
                totals["occluded"] += o["occlusion"] is not None and o["occlusion"] > 0
                totals["truncated"] += o["truncation"] is not None and o["truncation"] > 0
                # COCO: visible objects, the same numbers, its mask the PNG's
                a = by_key.get((meta["index"], o["instance"]))
                if not visible:
                    self.assertIsNone(a)
                    continue
                self.assertEqual(a["area"], visible)
                self.assertEqual(a["bbox"], o["bbox"])
                self.assertEqual(a["amodal_area"], amodal)
                self.assertEqual(a["amodal_bbox"], o["amodal_bbox"])
                self.assertEqual(a["occlusion"], o["occlusion"])
                self.assertEqual(a["truncation"], o["truncation"])
                self.assertEqual(a["kitti_occluded"], o["kitti"]["occluded"])
                self.assertEqual(a["kitti_truncated"], o["kitti"]["truncated"])
                self.assertTrue(np.array_equal(rle_decode(a["segmentation"]).astype(bool), mask))
                # the amodal mask: its area and box, and it holds the visible one
                am = rle_decode(a["amodal_segmentation"]).astype(bool)
                self.assertEqual(int(am.sum()), amodal)
                ys, xs = np.nonzero(am)
                self.assertEqual(a["amodal_bbox"], [int(xs.min()), int(ys.min()),
                                                    int(xs.max() - xs.min() + 1),
                                                    int(ys.max() - ys.min() + 1)])
                self.assertFalse((mask & ~am).any())
                totals["amodal_masks"] = totals.get("amodal_masks", 0) + 1
                totals["hidden_pixels"] = totals.get("hidden_pixels", 0) + int((am & ~mask).sum())
        return totals

    def check_alone(self, out, scenes):
        """amodal_segmentation is the instance pass of the object rendered
        alone: each scene rewritten with one object only, rendered with the
        synthpipe program (one run per instance id: the outputs are named by
        the scene's index), its instance PNG read with OpenCV."""
        with open(os.path.join(out, "coco_instances.json"), encoding="utf-8") as f:
            coco = json.load(f)
        by_instance = {}
        for a in coco["annotations"]:
            by_instance.setdefault(a["instance"], []).append(a)
        compared = 0
        for instance, anns in sorted(by_instance.items()):
            alone_dir = os.path.join(out + "-alone", str(instance))
            os.makedirs(alone_dir, exist_ok=True)
            files = []
            for a in anns:
                path = os.path.join(scenes, "scene_%08d.xml" % a["image_id"])
                tree = ET.parse(path)
                root = tree.getroot()
                for o in root.findall("object"):
                    if int(o.get("instance")) != instance:
                        root.remove(o)
                self.assertEqual(len(root.findall("object")), 1)
                files.append(os.path.join(alone_dir, os.path.basename(path)))
                tree.write(files[-1], encoding="utf-8", xml_declaration=True)
            subprocess.run([CLI, "render"] + files + ["--db", os.path.join(WORK, "db"),
                            "--out", os.path.join(alone_dir, "r"), "--quiet"], check=True)
            for a in anns:
                png = os.path.join(alone_dir, "r", "scene_%08d_instance.png" % a["image_id"])
                inst = cv2.imread(png, cv2.IMREAD_UNCHANGED)
                self.assertIsNotNone(inst, png)
                want = inst == instance
                self.assertTrue(np.array_equal(rle_decode(a["amodal_segmentation"]).astype(bool),
                                               want), (a["image_id"], instance))
                compared += 1
        return compared

    def test_pinhole(self):
        t = self.check(self.outs["pinhole"])
        # the scenes do exercise both fractions, and masks with hidden parts
        self.assertGreater(t["occluded"], 0)
        self.assertGreater(t["truncated"], 0)
        self.assertGreater(t["amodal_masks"], 0)
        self.assertGreater(t["hidden_pixels"], 0)

    def test_lens(self):
        t = self.check(self.outs["lens"])
        self.assertGreater(t["occluded"], 0)
        self.assertGreater(t["hidden_pixels"], 0)

    def test_amodal_segmentation_is_the_instance_alone(self):
        for name in ("pinhole", "lens"):
            out = self.outs[name]
            n = self.check_alone(out, os.path.join(os.path.dirname(out), "s"))
            self.assertGreater(n, 5, name)

    def test_lens_changes_only_the_picture_geometry(self):
        """The projection is the pinhole's, the same with the lens; truncation is
        the part of it the picture does not show: the barrel lens shows more of
        the field than the pinhole frame (its overscan, docs/post.md#overscan),
        so an object is never more truncated with it, and some are less."""
        less = 0
        for js in sorted(glob.glob(os.path.join(self.outs["pinhole"], "scene_*.json"))):
            other = os.path.join(self.outs["lens"], os.path.basename(js))
            with open(js, encoding="utf-8") as f, open(other, encoding="utf-8") as g:
                a, b = json.load(f), json.load(g)
            self.assertGreater(b["image"]["overscan"]["left"], 0)
            for p, q in zip(a["objects"], b["objects"]):
                self.assertEqual(p["projection_pixels"], q["projection_pixels"])
                if p["truncation"] is None:
                    self.assertIsNone(q["truncation"])
                    continue
                self.assertLessEqual(q["truncation"], p["truncation"])
                less += q["truncation"] < p["truncation"]
                if q["pixels"]:   # visible in the picture: not wholly truncated
                    self.assertLess(q["truncation"], 1)
        self.assertGreater(less, 0)


if __name__ == "__main__":
    CLI, WORK = sys.argv[1], sys.argv[2]
    unittest.main(argv=[sys.argv[0]] + sys.argv[3:], verbosity=2)
