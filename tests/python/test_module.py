# SPDX-License-Identifier: GPL-3.0-or-later
"""Tests of the _synthpipe module (native/python, docs/python-module.md).

Run by ctest as python_module (tests/python.cmake) with /usr/bin/python3, and
inside Blender by blender_native (tests/blender/native/test_native.py imports
these cases):

    SYNTHPIPE_NATIVE_DIR=build/python SYNTHPIPE_CLI=build/synthpipe \\
        /usr/bin/python3 -m unittest discover -s tests/python -v

The module comes from $SYNTHPIPE_NATIVE_DIR (the folder of the built
_synthpipe*.so), else the import path.  The command line (for the
bit-identity check) from $SYNTHPIPE_CLI.  EXR files are read with
OpenImageIO's Python binding (Debian python3-openimageio).
"""

import gc
import glob
import importlib.machinery
import importlib.util
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import threading
import time
import unittest

import numpy as np

ROOT = os.environ.get("SYNTHPIPE_SOURCE_DIR") or os.path.dirname(
    os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DB = os.path.join(ROOT, "materials_db")
SCENARIO = os.path.join(ROOT, "tests", "fixtures", "scenarios", "one-object.xml")


def load_module():
    """_synthpipe from $SYNTHPIPE_NATIVE_DIR, else from the import path."""
    if "_synthpipe" in sys.modules:
        return sys.modules["_synthpipe"]
    d = os.environ.get("SYNTHPIPE_NATIVE_DIR")
    if d:
        files = sorted(glob.glob(os.path.join(d, "_synthpipe*.so")))
        if not files:
            raise ImportError("no _synthpipe*.so in SYNTHPIPE_NATIVE_DIR=%s" % d)
        loader = importlib.machinery.ExtensionFileLoader("_synthpipe", files[0])
        spec = importlib.util.spec_from_file_location("_synthpipe", files[0], loader=loader)
        mod = importlib.util.module_from_spec(spec)
        sys.modules["_synthpipe"] = mod
        spec.loader.exec_module(mod)
        return mod
    import _synthpipe
    return _synthpipe


sp = load_module()


def rss_bytes():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


class Fixture:
    db = None
    sampler = None
    renderer = None

    @classmethod
    def get(cls):
        if cls.db is None:
            cls.db = sp.Database(DB)
            cls.sampler = sp.Sampler(sp.Scenario(SCENARIO), cls.db)
            cls.renderer = sp.Renderer(cls.db)
        return cls


class ModuleTest(unittest.TestCase):
    def setUp(self):
        fx = Fixture.get()
        self.db, self.sampler, self.r = fx.db, fx.sampler, fx.renderer
        self.tmp = tempfile.mkdtemp(prefix="sp-pymod-")

    def tearDown(self):
        shutil.rmtree(self.tmp, ignore_errors=True)

    # --- the API ---------------------------------------------------------------

    def test_import_and_types(self):
        self.assertTrue(issubclass(sp.Error, Exception))
        for name in ("Database", "Scenario", "Sampler", "Renderer", "Frame", "Pixels",
                     "parse_scene", "draw_text"):
            self.assertTrue(hasattr(sp, name), name)
            self.assertTrue(getattr(sp, name).__doc__, name)
        self.assertEqual(sp.PASSES, ("beauty", "depth", "normal", "albedo", "instance",
                                     "class", "material", "shadow_catcher"))
        with self.assertRaises(TypeError):
            sp.Frame()
        with self.assertRaises(TypeError):
            sp.Pixels()

    def test_database_and_scenario(self):
        info = self.db.info()
        self.assertEqual(info["name"], self.db.name)
        self.assertTrue(info["materials"] and info["models"] and info["environments"])
        for mid, m in info["models"].items():
            self.assertIn(m["class"], info["classes"])
        sc = self.sampler.scenario
        self.assertEqual(sc.name, "default")
        self.assertEqual(len(sc.params), sc.dimensions)
        self.assertEqual(len(self.sampler), 64)
        self.assertEqual(sorted(self.sampler.order()), list(range(64)))

    def test_scene_dict(self):
        d = self.sampler.scene(5)
        self.assertEqual(d["index"], 5)
        self.assertEqual(d["vector"], self.sampler.vector(5))
        self.assertEqual(d["xml"], self.sampler.xml(5))
        info = self.db.info()
        (obj,) = d["objects"]
        self.assertIn(obj["model"], info["models"])
        self.assertEqual(d["params"]["object.model"]["value"], obj["model"])
        self.assertEqual(list(obj["materials"]), list(info["models"][obj["model"]]["slots"]))
        for slot, mat in obj["materials"].items():
            self.assertIn(mat, info["materials"])
        self.assertIn(d["environment"]["id"], info["environments"])
        self.assertEqual(d["params"]["environment"]["value"], d["environment"]["id"])
        self.assertAlmostEqual(d["camera"]["fov"], 40.0)
        self.assertEqual(d["image"], {"width": 320, "height": 240, "spp": 32, "max_bounces": 8})
        # the dict is the scene text read back: parse_scene gives the same
        self.assertEqual(sp.parse_scene(d["xml"]), d)

    def test_param_map_is_the_samplers_mapping(self):
        # every sample's resolved value is param_map at the sample's u
        sc = self.sampler.scenario
        for i in range(len(self.sampler)):
            params = self.sampler.scene(i)["params"]
            for name in sc.params:
                p = params[name]
                if name == "object.material.*":
                    with self.assertRaises(ValueError):
                        self.sampler.param_map(name, [p["u"]])
                    continue
                (v,) = self.sampler.param_map(name, [p["u"]])
                self.assertEqual(v, p["value"], (i, name))
        # the distributions' ends: camera.elevation is normal(20, 10) clamped to [2, 60]
        lo, mid, hi = self.sampler.param_map("camera.elevation", [0.0, 0.5, 1.0])
        self.assertEqual((lo, mid), (2.0, 20.0))
        self.assertLessEqual(hi, 60.0)
        with self.assertRaises(KeyError):
            self.sampler.param_map("camera.nothing", [0.5])
        with self.assertRaises(TypeError):
            self.sampler.param_map("camera.fov", ["x"])

    def test_scene_dict_effects(self):
        xml = self.sampler.xml(5)
        self.assertEqual(sp.parse_scene(xml)["objects"][0]["effects"], {})
        i = xml.index("</slot>")
        xml = xml[:i] + '<effect type="dirt" amount="0.4" seed="17"/>' + xml[i:]
        d = sp.parse_scene(xml)
        (slot, effects), = d["objects"][0]["effects"].items()
        self.assertEqual(slot, list(d["objects"][0]["materials"])[0])
        (e,) = effects
        self.assertEqual((e["type"], e["seed"]), ("dirt", 17))
        self.assertAlmostEqual(e["amount"], 0.4, places=6)
        self.assertEqual(len(e["extent"]), 2)
        self.assertEqual(len(e["color"]), 3)
        self.assertTrue(self.r.render(xml, width=16, height=12, spp=1).complete)

    def test_scene_dict_ground_and_placement(self):
        # the bundled default: a ground, placed objects; the dict against the
        # scene text read with ElementTree
        import xml.etree.ElementTree as ET
        sampler = sp.Sampler(sp.Scenario(os.path.join(ROOT, "scenarios", "default.xml")), self.db)
        xml = sampler.xml(3)
        d = sp.parse_scene(xml)
        self.assertEqual(sampler.scene(3), d)
        root = ET.fromstring(xml)
        g = root.find("ground")
        self.assertEqual(d["ground"], {"mode": g.get("mode"), "size": float(g.get("size")),
                                       "material": g.find("slot").get("material"),
                                       "dome": None})
        pl = root.find("placement")
        self.assertEqual(d["placement"], {"requested": int(pl.get("requested")),
                                          "placed": int(pl.get("placed")), "failed": []})
        objs = root.findall("object")
        self.assertEqual([o["annotated"] for o in d["objects"]],
                         [o.get("annotated") != "false" for o in objs])
        self.assertEqual([o["random"] for o in d["objects"]],
                         [float(o.get("random")) for o in objs])
        # a catcher with a dome, a failure in the record
        xml2 = xml.replace(f'<ground mode="surface" size="{g.get("size")}"',
                           f'<ground mode="catcher" size="{g.get("size")}" dome="12.5" '
                           'dome_height="1.6"')
        xml2 = xml2.replace(f'<placement requested="{pl.get("requested")}" '
                            f'placed="{pl.get("placed")}"/>',
                            '<placement requested="9" placed="8">'
                            '<failed object="crate" instance="12" reason="overlap" '
                            'attempts="32"/></placement>')
        self.assertNotEqual(xml2, xml)
        d2 = sp.parse_scene(xml2)
        self.assertEqual(d2["ground"]["mode"], "catcher")
        self.assertEqual(d2["ground"]["dome"], {"radius": 12.5, "height": 1.6})
        self.assertEqual(d2["placement"], {"requested": 9, "placed": 8, "failed": [
            {"object": "crate", "instance": 12, "reason": "overlap", "attempts": 32}]})
        # the one-object fixture has neither
        d3 = self.sampler.scene(0)
        self.assertIsNone(d3["ground"])
        self.assertIsNone(d3["placement"])
        self.assertIsNone(d["background"])
        # a scene composited into a photo (docs/format-scene.md#background)
        im = root.find("image")
        bg = ('<background id="photo" image="backgrounds/photo.png" width="%s" height="%s" '
              'depth="backgrounds/photo_depth.exr" depth_scale="0.001" '
              'distortion="-0.1 0.01 0.001 0 0" labels="coco" labels_file="backgrounds/c.json" '
              'labels_image="photo.png" colour_match="statistics"/>'
              % (im.get("width"), im.get("height")))
        xml4 = re.sub(r"(</ground>)", r"\1" + bg, xml, count=1)
        self.assertNotEqual(xml4, xml)
        self.assertEqual(sp.parse_scene(xml4)["background"], {
            "id": "photo", "image": "backgrounds/photo.png", "width": int(im.get("width")),
            "height": int(im.get("height")), "depth": "backgrounds/photo_depth.exr",
            "depth_scale": 0.001, "occupancy": None,
            "distortion": (-0.1, 0.01, 0.001, 0.0, 0.0), "labels": "coco",
            "labels_file": "backgrounds/c.json", "labels_image": "photo.png",
            "colour_match": "statistics"})

    # --- rendering -------------------------------------------------------------

    def test_render_passes_and_flip(self):
        f = self.r.render(self.sampler.scene(1), width=48, height=32, spp=2)
        self.assertEqual((f.width, f.height, f.samples, f.complete), (48, 32, 2, True))
        passes = f.passes()
        chans = {"beauty": 4, "depth": 1, "normal": 3, "albedo": 3, "instance": 1, "class": 1,
                 "material": 1, "shadow_catcher": 3}
        for name, p in passes.items():
            self.assertEqual(p.channels, chans[name])
            self.assertEqual(len(p), 48 * 32 * chans[name])
            m = memoryview(p)
            self.assertEqual((m.format, m.itemsize, m.ndim), ("f", 4, 1))
        top = np.frombuffer(f.pixels("beauty"), np.float32).reshape(32, 48, 4)
        bottom = np.frombuffer(f.pixels("beauty", flip=True), np.float32).reshape(32, 48, 4)
        self.assertTrue(np.array_equal(top[::-1], bottom))
        inst = np.frombuffer(passes["instance"], np.float32)
        self.assertTrue(set(np.unique(inst)) <= {0.0, 1.0})
        self.assertGreater((inst == 1).sum(), 0)

    def test_progressive_equals_one_render(self):
        d = self.sampler.scene(2)
        a = self.r.render(d, width=40, height=30, spp=6)
        f = self.r.load(d, width=40, height=30, spp=6)
        self.assertEqual(f.samples, 0)
        self.assertTrue(f.render(1))
        self.assertTrue(f.render(2))
        self.assertTrue(f.render())            # the rest: 3
        self.assertEqual(f.samples, 6)
        for name in sp.PASSES:
            self.assertEqual(bytes(a.pixels(name)), bytes(f.pixels(name)), name)

    def test_progress_callback(self):
        seen = []
        f = self.r.render(self.sampler.scene(0), width=32, height=24, spp=5,
                          progress=lambda frac, n: seen.append((frac, n)))
        self.assertEqual([n for _, n in seen], [1, 2, 3, 4, 5])
        self.assertAlmostEqual(seen[-1][0], 1.0)
        self.assertTrue(f.complete)
        # a true return value stops the render after that pass
        f = self.r.load(self.sampler.scene(0), width=32, height=24, spp=5)
        self.assertFalse(f.render(progress=lambda frac, n: n >= 2))
        self.assertEqual(f.samples, 2)
        # an exception stops it and comes out of render()

        def boom(frac, n):
            raise KeyError("stop here")
        with self.assertRaises(KeyError):
            f.render(progress=boom)
        self.assertEqual(f.samples, 3)
        self.assertFalse(self.r.busy)

    def test_same_pixels_as_the_command_line(self):
        """One code path: the module's passes are those `synthpipe render`
        writes for the same scene description at the same settings."""
        cli = os.environ.get("SYNTHPIPE_CLI") or shutil.which("synthpipe")
        self.assertTrue(cli and os.access(cli, os.X_OK),
                        "set SYNTHPIPE_CLI to the synthpipe program (build/synthpipe)")
        try:
            import OpenImageIO as oiio
        except ImportError:
            self.fail("OpenImageIO's Python binding is needed to read the EXR: "
                      "apt-get install python3-openimageio (scripts/install-deps.sh)")
        index, spp = 7, 4
        xml = self.sampler.xml(index)
        scene_file = os.path.join(self.tmp, "scene_%08d.xml" % index)
        with open(scene_file, "w", encoding="utf-8") as fh:
            fh.write(xml)
        out = os.path.join(self.tmp, "out")
        subprocess.run([cli, "render", scene_file, "--db", DB, "--out", out, "--spp", str(spp),
                        "--quiet"], check=True)
        exr = glob.glob(os.path.join(out, "*.exr"))
        self.assertEqual(len(exr), 1, os.listdir(out))
        inp = oiio.ImageInput.open(exr[0])
        self.assertIsNotNone(inp, oiio.geterror())
        spec = inp.spec()
        names = list(spec.channelnames)
        data = inp.read_image(0, 0, 0, spec.nchannels, oiio.FLOAT)
        inp.close()
        self.assertIsNotNone(data)
        data = np.asarray(data, np.float32).reshape(spec.height, spec.width, spec.nchannels)
        f = self.r.render(xml, spp=spp)
        self.assertEqual((f.width, f.height), (spec.width, spec.height))
        beauty = np.frombuffer(f.pixels("beauty"), np.float32).reshape(f.height, f.width, 4)
        # the EXR stores the beauty as half (docs/format-outputs.md): the same
        # float rounded to nearest even must give the same 16 bits
        for c, ch in enumerate("RGBA"):
            exr_half = data[:, :, names.index("ViewLayer.Combined." + ch)].astype(np.float16)
            mine = beauty[:, :, c].astype(np.float16)
            self.assertTrue(np.array_equal(exr_half.view(np.uint16), mine.view(np.uint16)),
                            "channel %s differs in %d pixels" % (
                                ch, int((exr_half.view(np.uint16) != mine.view(np.uint16)).sum())))
        # float channels bit for bit
        depth = np.frombuffer(f.pixels("depth"), np.float32).reshape(f.height, f.width)
        self.assertTrue(np.array_equal(depth.view(np.uint32),
                                       data[:, :, names.index("ViewLayer.Depth.Z")].view(np.uint32)))
        normal = np.frombuffer(f.pixels("normal"), np.float32).reshape(f.height, f.width, 3)
        for c, ch in enumerate("XYZ"):
            self.assertTrue(np.array_equal(normal[:, :, c].view(np.uint32),
                                           data[:, :, names.index("ViewLayer.Normal." + ch)].view(np.uint32)))
        self.assertGreater(float(beauty[:, :, :3].max()), 0.0)

    def test_picture_size_and_overscan(self):
        """width/height are the passes' (the film, overscanned when the lens
        of the scene's <post> sees beyond the pinhole frame); out_width,
        out_height and overscan are the picture and the margins, as the
        written EXR's display and data windows (read with OpenImageIO) and
        the per-frame JSON's image.overscan say."""
        try:
            import OpenImageIO as oiio
        except ImportError:
            self.fail("OpenImageIO's Python binding is needed to read the EXR: "
                      "apt-get install python3-openimageio (scripts/install-deps.sh)")
        # without overscan: the picture is the film
        f = self.r.render(self.sampler.scene(0), width=40, height=30, spp=1)
        self.assertEqual((f.out_width, f.out_height, f.out_size, f.overscan),
                         (40, 30, (40, 30), (0, 0, 0, 0)))
        self.assertEqual(f.size, (40, 30))
        # with a barrel distortion: margins on every side
        lens = sp.Sampler(sp.Scenario(os.path.join(ROOT, "scenarios", "post-ablation.xml")),
                          self.db)
        f = self.r.render(lens.scene(0), width=64, height=48, spp=1)
        left, top, right, bottom = f.overscan
        self.assertEqual((f.out_width, f.out_height), (64, 48))
        self.assertEqual(f.out_size, (64, 48))
        self.assertGreater(min(left, top, right, bottom), 0)
        self.assertEqual(f.width, f.out_width + left + right)
        self.assertEqual(f.height, f.out_height + top + bottom)
        self.assertEqual(len(f.pixels("depth")), f.width * f.height)
        out = os.path.join(self.tmp, "lens")
        f.write(out)
        exr = [p for p in glob.glob(os.path.join(out, "*.exr")) if not p.endswith("_post.exr")]
        self.assertEqual(len(exr), 1, os.listdir(out))
        inp = oiio.ImageInput.open(exr[0])
        self.assertIsNotNone(inp, oiio.geterror())
        spec = inp.spec()
        inp.close()
        self.assertEqual((spec.full_x, spec.full_y, spec.full_width, spec.full_height),
                         (0, 0, f.out_width, f.out_height))
        self.assertEqual((spec.x, spec.y, spec.width, spec.height),
                         (-left, -top, f.width, f.height))
        js = [p for p in glob.glob(os.path.join(out, "*.json"))]
        self.assertEqual(len(js), 1, os.listdir(out))
        with open(js[0], encoding="utf-8") as fh:
            image = json.load(fh)["image"]
        self.assertEqual((image["width"], image["height"]), f.out_size)
        o = image["overscan"]
        self.assertEqual((o["left"], o["top"], o["right"], o["bottom"]), f.overscan)
        f.close()
        with self.assertRaises(ValueError):
            f.overscan

    # --- threads -----------------------------------------------------------------

    def test_gil_released_while_rendering(self):
        # No clock: Python code runs in this thread while the renderer reports a
        # render in progress, which is only possible with the GIL released (with
        # it held, this thread would wake up only after the whole render, when
        # busy is false again).  The render is far too long to end by itself
        # and is cancelled.
        f = self.r.load(self.sampler.scene(3), width=16, height=12, spp=1000000)
        res = {}

        def run():
            res["complete"] = f.render(step=1000)
        t = threading.Thread(target=run)
        t.start()
        ran = 0
        try:
            while not self.r.busy and t.is_alive():
                time.sleep(0.001)
            for _ in range(10000):
                if not self.r.busy:
                    break
                ran += 1
        finally:
            f.cancel()
            t.join()
        self.assertEqual(ran, 10000, "this thread ran only %d steps during the render" % ran)
        self.assertIs(res["complete"], False)
        self.assertLess(f.samples, 1000000)

    def test_cancel_stops_the_render(self):
        # No bound on how long the stop takes (a loaded machine could miss
        # any): the render returns incomplete, with fewer samples than asked.
        for how in ("frame", "renderer"):
            f = self.r.load(self.sampler.scene(4), width=320, height=240, spp=100000)
            res = {}

            def run():
                res["complete"] = f.render(step=1000)
            t = threading.Thread(target=run)
            t.start()
            while not self.r.busy:   # the render has started
                time.sleep(0.01)
            (f.cancel if how == "frame" else self.r.cancel)()
            t.join()
            self.assertIs(res["complete"], False)
            self.assertLess(f.samples, 100000)
            self.assertFalse(self.r.busy)
            f.close()

    def test_one_render_at_a_time(self):
        f = self.r.load(self.sampler.scene(4), width=320, height=240, spp=100000)
        t = threading.Thread(target=f.render)
        t.start()
        try:
            time.sleep(0.1)
            with self.assertRaises(RuntimeError):
                self.r.render(self.sampler.scene(0), width=8, height=8, spp=1)
            with self.assertRaises(RuntimeError):
                f.pixels()
        finally:
            f.cancel()
            t.join(10)
        self.assertFalse(t.is_alive(), "cancel() was lost")

    def test_cancel_is_never_lost(self):
        """A request at any moment stops the render in progress or the next
        one (never a busy loop that cannot be stopped)."""
        f = self.r.load(self.sampler.scene(4), width=64, height=48, spp=100000)
        for k in range(30):
            t = threading.Thread(target=f.render)
            t.start()
            time.sleep(0.001 * (k % 7))
            f.cancel()
            t.join(10)
            self.assertFalse(t.is_alive(), "cancel() was lost (round %d)" % k)
        f.close()

    # --- bad input ------------------------------------------------------------

    def test_bad_arguments(self):
        d = self.sampler.scene(0)
        with self.assertRaises(TypeError):
            sp.Database(42)
        with self.assertRaises(TypeError):
            sp.Sampler("scenario", self.db)
        with self.assertRaises(TypeError):
            self.r.render(42)
        with self.assertRaises(TypeError):
            self.r.render(d, width="wide", height=4)
        with self.assertRaises(TypeError):
            self.r.render(d, width=8, height=8, spp=1, progress=3)
        with self.assertRaises(ValueError):
            self.r.render(d, width=-1, height=10)
        with self.assertRaises(ValueError):
            self.r.render(d, width=10)
        with self.assertRaises(ValueError):
            self.r.render({"index": 1})
        with self.assertRaises(ValueError):
            self.r.render(d, width=8, height=8, spp=1).pixels("shadow")
        with self.assertRaises(TypeError):
            self.sampler.scene("0")
        with self.assertRaises(IndexError):
            self.sampler.scene(64)
        with self.assertRaises(IndexError):
            self.sampler.scene(-1)
        with self.assertRaises(ValueError):
            sp.Renderer(self.db, threads=-2)
        buf = np.zeros(4 * 4 * 4, np.float32)
        with self.assertRaises(ValueError):
            sp.draw_text(buf, 5, 4, 0, 0, "x")
        with self.assertRaises(TypeError):
            sp.draw_text(np.zeros(64, np.float64), 4, 4, 0, 0, "x")
        with self.assertRaises(TypeError):
            sp.draw_text(bytes(256), 4, 4, 0, 0, "x")   # read-only

    def test_errors_carry_file_and_line(self):
        with self.assertRaises(sp.Error) as cm:
            sp.Database(os.path.join(self.tmp, "nothing-here"))
        self.assertEqual(cm.exception.status, "SP_ERROR_INVALID_INPUT")
        self.assertIn("nothing-here", str(cm.exception))
        bad = os.path.join(self.tmp, "bad.xml")
        with open(bad, "w") as fh:
            fh.write('<?xml version="1.0"?>\n<scenario format="1" name="b">\n'
                     '  <sampling samples="-3"/>\n</scenario>\n')
        with self.assertRaises(sp.Error) as cm:
            sp.Scenario(bad)
        e = cm.exception
        self.assertEqual(e.status, "SP_ERROR_INVALID_INPUT")
        self.assertTrue(e.diagnostics)
        f, line, msg = e.diagnostics[0]
        self.assertEqual(f, bad)
        self.assertGreater(line, 0)
        self.assertIn("%s:%d: %s" % (f, line, msg), str(e).splitlines())
        with self.assertRaises(sp.Error) as cm:
            self.r.render("<scene format='1'>\n<oops/>\n</scene>", name="mine.xml")
        self.assertTrue(str(cm.exception).startswith("mine.xml:"), str(cm.exception))
        self.assertTrue(all(d[0] == "mine.xml" and d[1] >= 1 for d in cm.exception.diagnostics))
        # a scene whose environment map is not in the database
        d = self.sampler.scene(0)
        env = d["environment"]["file"]
        with self.assertRaises(sp.Error) as cm:
            self.r.render(d["xml"].replace(env, "hdri/no_such_map.exr"), width=8, height=8)
        self.assertIn("no_such_map", str(cm.exception))
        self.assertIn("<scene>", str(cm.exception))

    # --- resources ---------------------------------------------------------------

    def test_memory_stays_flat_over_100_renders(self):
        d = self.sampler.scene(6)

        def once():
            f = self.r.render(d, width=64, height=48, spp=2)
            f.passes(flip=True)
            np.frombuffer(f.pixels(), np.float32).sum()
        for _ in range(10):   # warm up: caches, allocator pools
            once()
        gc.collect()
        before = rss_bytes()
        for _ in range(100):
            once()
        gc.collect()
        grown = rss_bytes() - before
        # one frame with its passes is ~0.2 MB: a leak of any of them shows
        self.assertLess(grown, 4 << 20, "RSS grew by %.1f MB over 100 renders" % (grown / 2**20))

    def test_draw_text(self):
        w, h = 64, 20
        buf = np.zeros((h, w, 4), np.float32)
        sp.draw_text(buf, w, h, 1, 1, "Hi #3", color=(1, 0.5, 0.25, 1), scale=1)
        ink = buf[:, :, 3] > 0
        self.assertTrue(ink.any())
        ys, xs = np.nonzero(ink)
        self.assertGreaterEqual(ys.min(), 1)
        self.assertLess(ys.max(), 1 + sp.FONT_HEIGHT)
        self.assertLess(xs.max(), 1 + 5 * sp.FONT_WIDTH)
        self.assertTrue(np.allclose(buf[ink][:, :3], (1, 0.5, 0.25)))
        # flip: the same picture upside down; scale 2: twice as large
        flipped = np.zeros_like(buf)
        sp.draw_text(flipped, w, h, 1, 1, "Hi #3", color=(1, 0.5, 0.25, 1), flip=True)
        self.assertTrue(np.array_equal(flipped[::-1], buf))
        big = np.zeros((40, 128, 4), np.float32)
        sp.draw_text(big, 128, 40, 0, 0, "Hi #3", scale=2)
        self.assertEqual(int((big[:, :, 3] > 0).sum()), 4 * int(ink.sum()))
        # into a frame's own pixels
        p = self.r.render(self.sampler.scene(0), width=32, height=16, spp=1).pixels()
        sp.draw_text(p, 32, 16, 0, 0, "A", background=(0, 0, 0, 1))
        a = np.frombuffer(p, np.float32).reshape(16, 32, 4)
        self.assertEqual(float(a[0:10, 0:6, 3].min()), 1.0)


if __name__ == "__main__":
    unittest.main()
