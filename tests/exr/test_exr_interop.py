# SPDX-License-Identifier: GPL-3.0-or-later
"""The EXR of `synthpipe render` read the way compositors read it
(docs/format-outputs.md): Blender's multilayer channel names, the Cryptomatte
layers and manifests, chromaticities, worldToCamera and worldToNDC.

Run by ctest as exr_interop (tests/exr.cmake):

    /usr/bin/python3 tests/exr/test_exr_interop.py SYNTHPIPE WORK [--blender BLENDER] [CASES]

exr_blender runs the class Blender with --blender: Blender 3.4 opens the
file as a multilayer image, its compositor lists the passes, and its
Cryptomatte node extracts mattes by name through the manifest
(blender_multilayer.py), equal to the coverages of the file.

The EXR is read with OpenImageIO's Python binding (python3-openimageio).
Oracles: MurmurHash3_x86_32 written here from the algorithm (checked on
published vectors and on ids Blender 3.4 wrote), the scene description's
camera (position, target, up, fov), the id passes of the same file, and the
geometry (the floor is the plane z = 0, the ball a sphere of radius 1).
"""

import json
import os
import shutil
import struct
import sys
import tempfile
import unittest
import xml.etree.ElementTree as ET

import numpy as np
import OpenImageIO as oiio

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import scene  # noqa: E402

CLI = WORK = BLENDER = None


def murmur3_32(data, seed=0):
    """MurmurHash3_x86_32 of bytes."""
    m = 0xFFFFFFFF
    h = seed
    n = len(data) // 4 * 4
    for i in range(0, n, 4):
        k = int.from_bytes(data[i:i + 4], "little")
        k = (k * 0xCC9E2D51) & m
        k = ((k << 15) | (k >> 17)) & m
        k = (k * 0x1B873593) & m
        h ^= k
        h = ((h << 13) | (h >> 19)) & m
        h = (h * 5 + 0xE6546B64) & m
    tail = data[n:]
    k = 0
    for j, b in enumerate(tail):
        k |= b << (8 * j)
    if tail:
        k = (k * 0xCC9E2D51) & m
        k = ((k << 15) | (k >> 17)) & m
        k = (k * 0x1B873593) & m
        h ^= k
    h ^= len(data)
    h ^= h >> 16
    h = (h * 0x85EBCA6B) & m
    h ^= h >> 13
    h = (h * 0xC2B2AE35) & m
    h ^= h >> 16
    return h


def crypto_bits(name):
    """The float32 bits of a name's Cryptomatte id: the exponent clamped to
    1..254 (the specification's hash_to_float)."""
    h = murmur3_32(name.encode("utf-8"))
    exp = min(max((h >> 23) & 0xFF, 1), 254)
    return (h & ~(0xFF << 23)) | (exp << 23)


def bits_of(values):
    return np.ascontiguousarray(values, np.float32).view(np.uint32)


class Exr(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.exr, cls.scene_file, cls.db = scene.render(CLI, WORK)
        inp = oiio.ImageInput.open(cls.exr)
        assert inp, oiio.geterror()
        cls.spec = inp.spec()
        cls.names = list(cls.spec.channelnames)
        data = inp.read_image(0, 0, 0, cls.spec.nchannels, oiio.FLOAT)
        inp.close()
        cls.px = np.asarray(data, np.float32).reshape(cls.spec.height, cls.spec.width, -1)
        # uint channels exactly (OIIO converts them to float on a FLOAT read;
        # ids are small here, so exact, but read them natively all the same)
        cls.ids = {}
        inp = oiio.ImageInput.open(cls.exr)
        for name in ("IndexOB", "IndexMA", "IndexClass"):
            c = cls.names.index("ViewLayer.%s.X" % name)
            a = inp.read_image(0, 0, c, c + 1, oiio.UINT32)
            cls.ids[name] = np.asarray(a, np.uint32).reshape(cls.spec.height, cls.spec.width)
        inp.close()
        cls.root = ET.parse(cls.scene_file).getroot()

    def ch(self, name):
        return self.px[:, :, self.names.index(name)]

    def attr(self, name):
        v = self.spec.getattribute(name)
        self.assertIsNotNone(v, "no attribute %s in %s" % (name, self.exr))
        return v

    # --- names ---------------------------------------------------------------

    def test_murmur3_vectors(self):
        self.assertEqual(murmur3_32(b""), 0)
        self.assertEqual(murmur3_32(b"hello"), 0x248BFA47)
        self.assertEqual(murmur3_32(b"The quick brown fox jumps over the lazy dog"), 0x2E4FF723)
        # written by Blender 3.4 (Cycles, OPEN_EXR_MULTILAYER): the key of its
        # object, material and asset Cryptomattes and the id of "Cube"
        for layer, key in (("ViewLayer.CryptoObject", "542cafa"),
                           ("ViewLayer.CryptoMaterial", "c7dbf5e"),
                           ("ViewLayer.CryptoAsset", "aa21542")):
            self.assertEqual(("%08x" % murmur3_32(layer.encode()))[:7], key)
        self.assertEqual("%08x" % crypto_bits("Cube"), "a8fce865")

    def test_channel_layout(self):
        types = {self.names[i]: str(self.spec.channelformat(i)) for i in range(len(self.names))}
        want = {}
        for c in "RGBA":
            want["ViewLayer.Combined." + c] = "half"
        want["ViewLayer.Depth.Z"] = "float"
        for c in "XYZ":
            want["ViewLayer.Normal." + c] = "float"
        for c in "RGB":
            want["ViewLayer.Albedo." + c] = "half"
        for p in ("IndexOB", "IndexMA", "IndexClass"):
            want["ViewLayer.%s.X" % p] = "uint"
        for t in ("CryptoObject", "CryptoMaterial", "CryptoClass"):
            for layer in range(3):
                for c in "rgba":
                    want["ViewLayer.%s%02d.%s" % (t, layer, c)] = "float"
        self.assertEqual(types, want)
        # every channel is LAYER.PASS.CHANNEL: what Blender's multilayer
        # reader and Nuke split into layers
        for n in self.names:
            self.assertEqual(len(n.split(".")), 3, n)

    # --- Cryptomatte ---------------------------------------------------------

    def scene_names(self):
        objs = self.root.findall("object")
        return ({o.get("name") for o in objs},
                {s.get("material") for o in objs for s in o.findall("slot")},
                {o.get("class") for o in objs})

    def manifests(self):
        out = {}
        for t in ("CryptoObject", "CryptoMaterial", "CryptoClass"):
            name = "ViewLayer." + t
            key = "%08x" % murmur3_32(name.encode())
            key = key[:7]
            self.assertEqual(self.attr("cryptomatte/%s/name" % key), name)
            self.assertEqual(self.attr("cryptomatte/%s/hash" % key), "MurmurHash3_32")
            self.assertEqual(self.attr("cryptomatte/%s/conversion" % key), "uint32_to_float32")
            out[t] = json.loads(self.attr("cryptomatte/%s/manifest" % key))
        return out

    def test_manifest_decodes_to_the_scene_names(self):
        m = self.manifests()
        objects, materials, classes = self.scene_names()
        self.assertEqual(objects, {"floor", "ball", "box"})
        self.assertEqual(materials, {"white", "mirror"})
        self.assertEqual(set(m["CryptoObject"]), objects)
        self.assertEqual(set(m["CryptoMaterial"]), materials)
        self.assertEqual(set(m["CryptoClass"]), classes)
        for t in m:
            for name, hexid in m[t].items():
                self.assertRegex(hexid, "^[0-9a-f]{8}$")
                self.assertEqual(int(hexid, 16), crypto_bits(name), "%s %s" % (t, name))

    def ranks(self, t):
        """ids (uint32 bits) and coverages, (H, W, 6) each."""
        ids, cov = [], []
        for layer in range(3):
            base = "ViewLayer.%s%02d." % (t, layer)
            ids += [bits_of(self.ch(base + "r")), bits_of(self.ch(base + "b"))]
            cov += [self.ch(base + "g"), self.ch(base + "a")]
        return np.stack(ids, -1), np.stack(cov, -1)

    def test_rank0_matches_the_id_passes(self):
        m = self.manifests()
        objs = self.root.findall("object")
        by_instance = {int(o.get("instance")): o.get("name") for o in objs}
        by_class = {int(o.get("class_id")): o.get("class") for o in objs}
        # material ids: 1 + the index of the material in the database, sorted by id
        mats = sorted(os.path.splitext(f)[0] for f in os.listdir(os.path.join(self.db, "materials")))
        by_material = {i + 1: n for i, n in enumerate(mats)}
        alpha = self.ch("ViewLayer.Combined.A")
        for t, pas, table in (("CryptoObject", "IndexOB", by_instance),
                              ("CryptoMaterial", "IndexMA", by_material),
                              ("CryptoClass", "IndexClass", by_class)):
            ids, cov = self.ranks(t)
            passid = self.ids[pas]
            want = np.zeros_like(passid)
            for v, name in table.items():
                want[passid == v] = int(m[t][name], 16)
            hit = passid != 0
            full = hit & (cov[:, :, 0] == 1.0)
            self.assertGreater(int(full.sum()), 0.6 * hit.sum(), t)
            # a pixel all of whose samples saw one item: its rank 0 is the
            # id pass's (the ray through the centre) there
            self.assertTrue(np.array_equal(ids[:, :, 0][full], want[full]), t)
            # elsewhere the centre's id is among the ranks, nearly always first
            agree = (ids[:, :, 0] == want) & hit
            self.assertGreater(agree.sum() / hit.sum(), 0.95, t)
            # the coverages: non-increasing, summing to the alpha (the fraction
            # of the samples that hit something; alpha is half)
            self.assertTrue(np.all(np.diff(cov, axis=-1) <= 0), t)
            self.assertTrue(np.all((cov > 0) == (ids != 0)), t)
            np.testing.assert_allclose(cov.sum(-1), alpha, atol=1e-3, err_msg=t)
            # every id is in the manifest
            known = {int(v, 16) for v in m[t].values()} | {0}
            self.assertTrue(set(np.unique(ids).tolist()) <= known, t)

    # --- attributes ----------------------------------------------------------

    def test_chromaticities(self):
        c = self.attr("chromaticities")
        np.testing.assert_allclose(c, (0.64, 0.33, 0.30, 0.60, 0.15, 0.06, 0.3127, 0.3290),
                                   atol=1e-6)

    def matrices(self):
        w2c = np.array(self.attr("worldToCamera"), np.float64).reshape(4, 4)
        w2n = np.array(self.attr("worldToNDC"), np.float64).reshape(4, 4)
        return w2c, w2n

    @staticmethod
    def apply(m, p):
        """Imath's multVecMatrix: row vector times M, then divide by w."""
        h = np.concatenate([p, np.ones(p.shape[:-1] + (1,))], -1) @ m
        return h[..., :3] / h[..., 3:]

    def test_camera_matrices_match_the_scene_camera(self):
        cam = self.root.find("camera")
        pos = np.array(cam.find("position").text.split(), float)
        target = np.array(cam.find("target").text.split(), float)
        up = np.array(cam.find("up").text.split(), float)
        fov = np.radians(float(cam.get("fov")))
        fwd = (target - pos) / np.linalg.norm(target - pos)
        right = np.cross(fwd, up)
        right /= np.linalg.norm(right)
        up2 = np.cross(right, fwd)
        w, h = scene.WIDTH, scene.HEIGHT
        f = 0.5 * w / np.tan(0.5 * fov)      # the horizontal field of view
        w2c, w2n = self.matrices()
        rng = np.random.default_rng(3)
        pts = rng.uniform(-3, 3, (50, 3))
        cam_pts = np.stack([(pts - pos) @ right, (pts - pos) @ up2, (pts - pos) @ fwd], -1)
        # OpenEXR's camera space: x right, y up, z the viewing direction
        np.testing.assert_allclose(self.apply(w2c, pts), cam_pts, atol=2e-5)
        front = cam_pts[:, 2] > 0.5
        ndc = self.apply(w2n, pts[front])
        z = cam_pts[front, 2]
        np.testing.assert_allclose(ndc[:, 0], 0.5 + f * cam_pts[front, 0] / z / w, atol=2e-6)
        np.testing.assert_allclose(ndc[:, 1], 0.5 - f * cam_pts[front, 1] / z / h, atol=2e-6)

    def test_world_to_ndc_against_the_render(self):
        """Pixels of the render put back into the world through the header's
        matrices land on the surfaces they show; the ball's centre projects
        to the middle of its mask."""
        w2c, w2n = self.matrices()
        w, h = scene.WIDTH, scene.HEIGHT
        depth = self.ch("ViewLayer.Depth.Z").astype(np.float64)
        inst = self.ids["IndexOB"]
        ys, xs = np.mgrid[0:h, 0:w]
        # NDC of each pixel centre, z = 1 / depth (docs/format-outputs.md)
        hit = inst != 0
        ndc = np.stack([(xs + 0.5) / w, (ys + 0.5) / h, 1.0 / np.where(hit, depth, 1)], -1)
        world = self.apply(np.linalg.inv(w2n), ndc)
        floor = inst == 1
        ball = inst == 2
        self.assertGreater(int(floor.sum()), 1000)
        self.assertGreater(int(ball.sum()), 100)
        self.assertLess(float(np.abs(world[floor][:, 2]).max()), 2e-3)
        r = np.linalg.norm(world[ball] - np.array(scene.BALL), axis=-1)
        self.assertLess(float(np.abs(r - 1).max()), 0.02)   # the tessellated sphere
        # worldToCamera's z is the depth pass
        zc = self.apply(w2c, world[hit])[:, 2]
        np.testing.assert_allclose(zc, depth[hit], rtol=1e-4)
        # the projected centre against the mask's centroid (pixel units)
        c = self.apply(w2n, np.array([scene.BALL], float))[0]
        cx, cy = xs[ball].mean() + 0.5, ys[ball].mean() + 0.5
        self.assertLess(abs(c[0] * w - cx), 1.0)
        self.assertLess(abs(c[1] * h - cy), 1.0)


class Blender(Exr):
    """What Blender 3.4 makes of the file (blender_multilayer.py)."""

    def test_blender_reads_the_layers_and_mattes(self):
        self.assertTrue(BLENDER, "--blender BLENDER is needed for this case")
        objects, materials, classes = self.scene_names()
        wanted = (["ViewLayer.CryptoObject:" + n for n in sorted(objects)] +
                  ["ViewLayer.CryptoMaterial:" + n for n in sorted(materials)] +
                  ["ViewLayer.CryptoClass:" + n for n in sorted(classes)])
        out = os.path.join(WORK, "blender")
        here = os.path.dirname(os.path.abspath(__file__))
        import subprocess
        r = subprocess.run([BLENDER, "-b", "--factory-startup", "--python-exit-code", "1", "-P",
                            os.path.join(here, "blender_multilayer.py"), "--", self.exr,
                            str(scene.WIDTH), str(scene.HEIGHT), out] + wanted,
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        self.assertEqual(r.returncode, 0, r.stdout[-3000:])
        with open(os.path.join(out, "result.json"), encoding="utf-8") as f:
            res = json.load(f)
        self.assertEqual(res["type"], "MULTILAYER")
        self.assertEqual(res["layer"], "ViewLayer")
        # the Image node's sockets: Combined as Image-like "Combined" + "Alpha",
        # then every other pass by name
        self.assertEqual(set(res["outputs"]), {
            "Combined", "Alpha", "Depth", "Normal", "Albedo", "IndexOB", "IndexMA", "IndexClass",
            "CryptoObject00", "CryptoObject01", "CryptoObject02",
            "CryptoMaterial00", "CryptoMaterial01", "CryptoMaterial02",
            "CryptoClass00", "CryptoClass01", "CryptoClass02"})
        self.assertEqual(len(res["mattes"]), len(wanted))
        for item, matte in zip(wanted, res["mattes"]):
            layer, name = item.split(":", 1)
            self.assertEqual(matte["layer"], layer)
            # the matte Blender extracted: the coverage of the name's id over
            # the ranks of our layers
            ids, cov = self.ranks(layer.split(".")[1])
            want = (cov * (ids == crypto_bits(name))).sum(-1)
            self.assertGreater(float(want.max()), 0.99, item)
            inp = oiio.ImageInput.open(matte["file"])
            self.assertIsNotNone(inp, oiio.geterror())
            got = np.asarray(inp.read_image(0, 0, 0, 1, oiio.FLOAT), np.float32)
            inp.close()
            got = got.reshape(scene.HEIGHT, scene.WIDTH)
            np.testing.assert_allclose(got, want, atol=1e-6, err_msg=item)


if __name__ == "__main__":
    if len(sys.argv) < 3:
        sys.exit("usage: test_exr_interop.py SYNTHPIPE WORK [unittest args]")
    CLI, WORK = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
    rest = sys.argv[3:]
    if rest[:1] == ["--blender"]:
        BLENDER, rest = rest[1], rest[2:]
    shutil.rmtree(WORK, ignore_errors=True)
    os.makedirs(WORK)
    unittest.main(argv=[sys.argv[0]] + rest, verbosity=2)
