# SPDX-License-Identifier: GPL-3.0-or-later
"""Tests of the training loaders (synthpipe.torch, synthpipe.yolo;
docs/training.md; tests/report.cmake).

    SYNTHPIPE_CLI=build/synthpipe SP_REPORT_DATA=DIR SP_REPORT_WORK=DIR \\
    PYTHONPATH=build/python /usr/bin/python3 -m unittest test_loaders

The datasets are those of tests/report/make_dataset.py in SP_REPORT_DATA:
a `synthpipe run` dataset (run/) and a `synthpipe render` folder (render/).
The oracles are the files the renderer wrote, read here independently: the
per-frame JSON's boxes and pixel counts, the 16-bit instance PNG and the EXR
passes (OpenImageIO), the picture (OpenImageIO).
"""
import glob
import json
import os
import subprocess
import unittest

import numpy as np
import OpenImageIO as oiio
import torch

from synthpipe.torch import SynthpipeDetection, collate

CLI = os.environ["SYNTHPIPE_CLI"]
DATA = os.environ["SP_REPORT_DATA"]
WORK = os.environ["SP_REPORT_WORK"]


def read(path, fmt=oiio.UINT8):
    inp = oiio.ImageInput.open(path)
    a = inp.read_image(fmt)
    inp.close()
    return a


def metas(dataset):
    """(folder, per-frame JSON, expected image id) of every frame, in the
    loader's order: a run dataset's manifest order (frame ids), else by
    sample index."""
    manifest = os.path.join(dataset, "dataset.json")
    out = []
    if os.path.exists(manifest):
        with open(manifest) as fh:
            for e in json.load(fh)["frames"]:
                p = os.path.join(dataset, e["files"]["meta"]["path"])
                with open(p) as fh2:
                    out.append((os.path.dirname(p), json.load(fh2), e["id"]))
        return out
    for p in sorted(glob.glob(os.path.join(dataset, "scene_*.json"))):
        with open(p) as fh:
            m = json.load(fh)
        out.append((dataset, m, m["index"]))
    return sorted(out, key=lambda t: t[1]["index"])


def coco_path(dataset):
    p = os.path.join(dataset, "coco_instances.json")
    return p if os.path.exists(p) else os.path.join(dataset, "all", "coco_instances.json")


class TorchDatasetTest(unittest.TestCase):
    """synthpipe.torch on the `synthpipe run` dataset."""
    DATASET = os.path.join(DATA, "run")

    @classmethod
    def setUpClass(cls):
        cls.ds = SynthpipeDetection(cls.DATASET, masks=True, depth=True)
        cls.metas = metas(cls.DATASET)

    def test_length_and_classes(self):
        self.assertEqual(len(self.ds), len(self.metas))
        self.assertEqual(len(self.ds), 16)
        with open(coco_path(self.DATASET)) as fh:
            coco = json.load(fh)
        self.assertEqual(self.ds.categories, {c["id"]: c["name"] for c in coco["categories"]})
        self.assertEqual(self.ds.num_classes, max(c["id"] for c in coco["categories"]) + 1)

    def test_items_against_the_files(self):
        for i, (folder, meta, image_id) in enumerate(self.metas):
            image, t = self.ds[i]
            stem = os.path.splitext(meta["image"]["file"])[0]
            W, H = meta["image"]["width"], meta["image"]["height"]
            # the picture, as floats in [0, 1]
            png = read(os.path.join(folder, meta["image"]["file"]))[:, :, :3]
            self.assertEqual(tuple(image.shape), (3, H, W))
            self.assertEqual(image.dtype, torch.float32)
            np.testing.assert_array_equal((image * 255).round().to(torch.uint8).permute(1, 2, 0).numpy(), png)
            vis = [o for o in meta["objects"] if o["pixels"] > 0]
            self.assertEqual(t["image_id"].item(), image_id)
            self.assertEqual(t["boxes"].shape, (len(vis), 4))
            self.assertEqual(t["labels"].tolist(), [o["class_id"] for o in vis])
            self.assertEqual(t["instances"].tolist(), [o["instance"] for o in vis])
            self.assertEqual(t["area"].tolist(), [float(o["pixels"]) for o in vis])
            ids = read(os.path.join(folder, stem + "_instance.png"), oiio.UINT16)[:, :, 0]
            self.assertEqual(tuple(t["masks"].shape), (len(vis), H, W))
            self.assertEqual(t["masks"].dtype, torch.uint8)
            for k, o in enumerate(vis):
                m = t["masks"][k].numpy().astype(bool)
                np.testing.assert_array_equal(m, ids == o["instance"])
                self.assertEqual(int(m.sum()), o["pixels"])
                ys, xs = np.nonzero(m)
                x0, y0, x1, y1 = t["boxes"][k].tolist()
                # the box's pixel edges enclose the mask exactly
                self.assertEqual((x0, y0, x1, y1),
                                 (xs.min(), ys.min(), xs.max() + 1.0, ys.max() + 1.0))
            # depth: the EXR's Z pass, 0 on the background (+inf in the file)
            inp = oiio.ImageInput.open(os.path.join(folder, meta["image"]["exr"]))
            names = list(inp.spec().channelnames)
            c = names.index("ViewLayer.Depth.Z")
            z = inp.read_image(0, 0, c, c + 1, oiio.FLOAT)[:, :, 0]
            inp.close()
            d = t["depth"][0].numpy()
            self.assertEqual(d.shape, (H, W))
            fin = np.isfinite(z)
            np.testing.assert_array_equal(d[fin], z[fin])
            self.assertTrue(np.all(d[~fin] == 0))
            self.assertTrue(np.all(fin[ids > 0]))   # every object pixel has a depth

    def test_loader_batches(self):
        loader = torch.utils.data.DataLoader(self.ds, batch_size=3, collate_fn=collate)
        images, targets = next(iter(loader))
        self.assertEqual(len(images), 3)
        self.assertEqual(len(targets), 3)
        self.assertIn("boxes", targets[0])

    def test_options(self):
        ds = SynthpipeDetection(self.DATASET, masks=False, depth=False)
        _, t = ds[0]
        self.assertNotIn("masks", t)
        self.assertNotIn("depth", t)
        seen = []
        ds = SynthpipeDetection(self.DATASET, masks=False,
                                transforms=lambda im, tg: (seen.append(1) or im.flip(-1), tg))
        im, _ = ds[1]
        self.assertEqual(seen, [1])
        with self.assertRaises(IndexError):
            ds[len(ds)]
        self.assertEqual(ds[-1][1]["image_id"], ds[len(ds) - 1][1]["image_id"])


class RenderTorchDatasetTest(TorchDatasetTest):
    """The same on the `synthpipe render` folder of the same samples."""
    DATASET = os.path.join(DATA, "render")


class YoloTest(unittest.TestCase):
    """`synthpipe yolo` on the run dataset (its one split `all`) and on the
    render folder (no split)."""

    def test_labels_give_back_the_boxes(self):
        for name, group in (("run", "all"), ("render", "")):
            with self.subTest(name):
                self.check(os.path.join(DATA, name), os.path.join(WORK, "yolo-" + name), group)

    def check(self, dataset, out, group):
        r = subprocess.run([CLI, "yolo", dataset, "--out", out, "--quiet"],
                           capture_output=True, text=True)
        self.assertEqual(r.returncode, 0, r.stderr)
        with open(os.path.join(out, "data.yaml")) as fh:
            yaml = fh.read()
        with open(coco_path(dataset)) as fh:
            cats = sorted((c["id"], c["name"]) for c in json.load(fh)["categories"])
        self.assertIn("nc: %d\n" % len(cats), yaml)
        for i, (cid, name) in enumerate(cats):
            self.assertIn("  %d: %s\n" % (i, name), yaml)
        base = os.path.join(out, group) if group else out
        self.assertIn("train: %s\n" % os.path.join(group, "images"), yaml)
        index = {cid: i for i, (cid, _) in enumerate(cats)}
        for folder, meta, _ in metas(dataset):
            stem = os.path.splitext(meta["image"]["file"])[0]
            W, H = meta["image"]["width"], meta["image"]["height"]
            img = os.path.join(base, "images", meta["image"]["file"])
            with open(img, "rb") as a, open(os.path.join(folder, meta["image"]["file"]), "rb") as b:
                self.assertEqual(a.read(), b.read())
            with open(os.path.join(base, "labels", stem + ".txt")) as fh:
                rows = [line.split() for line in fh.read().splitlines()]
            vis = [o for o in meta["objects"] if o["pixels"] > 0]
            self.assertEqual(len(rows), len(vis))
            for row, o in zip(rows, vis):
                c, xc, yc, w, h = int(row[0]), *map(float, row[1:])
                self.assertEqual(c, index[o["class_id"]])
                x, y, bw, bh = o["bbox"]
                self.assertAlmostEqual((xc - w / 2) * W, x, delta=1e-3)
                self.assertAlmostEqual((yc - h / 2) * H, y, delta=1e-3)
                self.assertAlmostEqual(w * W, bw, delta=1e-3)
                self.assertAlmostEqual(h * H, bh, delta=1e-3)
                self.assertTrue(0 <= xc - w / 2 and xc + w / 2 <= 1 + 1e-6)

    def test_bad_input(self):
        r = subprocess.run([CLI, "yolo", os.path.join(WORK, "nothing-here")],
                           capture_output=True, text=True)
        self.assertEqual(r.returncode, 2)
        self.assertIn("not a folder", r.stderr)


if __name__ == "__main__":
    unittest.main()
