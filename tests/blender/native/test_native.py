# SPDX-License-Identifier: GPL-3.0-or-later
"""The native module inside Blender (ctest blender_native, tests/python.cmake).

Run by tests/blender/run.py --tests native.  The module is found the way the
add-on finds it (addon/native_preview.py: the add-on's _native/ folder, else
$SYNTHPIPE_NATIVE_DIR, which ctest sets to build/python).  A missing module is
a failure here, not a skip.

* every case of tests/python/test_module.py (import, the command line's
  pixels bit for bit, the GIL released while rendering, cancel within 0.5 s,
  bad arguments, file:line errors, memory flat over 100 renders, ...), now
  in Blender's Python;
* a frame's pixels go into an Image with Image.pixels.foreach_set straight
  from the buffer (bottom row first with flip=True);
* the add-on's "Render preview" operator: in background mode the worker runs
  synchronously (start_preview(sync=True)); the contact sheet has the size
  of the layout, its tiles are rendered and labelled, the native sampler
  picked the materials of the randomizer check, and the asynchronous path
  (thread + timer driven by hand) gives the same image and can be cancelled;
* the preview's effects: with steel accepting dirt, dirt at amount 1 changes
  the sheet (the tiles showing steel), at amount 0 the sheet is bit-identical
  to the one without effects, the tiles' materials are the same either way,
  and dirt lies exactly on the slots whose material accepts it.
"""

import math
import os
import sys
import time
import unittest

import bpy
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(HERE)))
sys.path.insert(0, os.path.join(ROOT, "tests", "python"))
sys.path.insert(0, os.path.dirname(HERE))   # tests/blender: test_preview's helpers


def _addon():
    mod = sys.modules.get("synthpipe")
    if mod is None:
        raise RuntimeError("run through tests/blender/run.py (it registers the add-on)")
    return mod


native_preview = sys.modules[_addon().__name__ + ".native_preview"]
properties = sys.modules[_addon().__name__ + ".properties"]
# the module as the add-on loads it; test_module then uses the same one
sys.modules.setdefault("_synthpipe", native_preview.load_native())

from test_module import ModuleTest  # noqa: E402,F401  (run here too)
import test_preview as tp  # noqa: E402

sp = sys.modules["_synthpipe"]


class BlenderImageTest(unittest.TestCase):
    def test_foreach_set_from_the_buffer(self):
        db = sp.Database(os.path.join(ROOT, "materials_db"))
        sampler = sp.Sampler(sp.Scenario(os.path.join(ROOT, "scenarios", "default.xml")), db)
        f = sp.Renderer(db).render(sampler.scene(0), width=40, height=30, spp=2)
        img = bpy.data.images.new("sp-test", 40, 30, alpha=True, float_buffer=True)
        try:
            px = f.pixels(flip=True)
            img.pixels.foreach_set(px)
            got = np.empty(40 * 30 * 4, np.float32)
            img.pixels.foreach_get(got)
            self.assertTrue(np.array_equal(got, np.frombuffer(px, np.float32)))
            top = np.frombuffer(f.pixels(), np.float32).reshape(30, 40, 4)
            self.assertTrue(np.array_equal(got.reshape(30, 40, 4)[::-1], top))
        finally:
            bpy.data.images.remove(img)


class RenderPreviewTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.mats, cls.objs = tp.build_test_file()
        tp.select(["Chair", "TV"])
        p = bpy.context.scene.synthpipe_native
        p.mode = 'GRID'
        p.tile_size = 48
        p.spp = 4
        bpy.context.scene.synthpipe.preview_count = 4

    @classmethod
    def tearDownClass(cls):
        native_preview.shutdown()
        img = bpy.data.images.get(native_preview.IMAGE_NAME)
        if img is not None:
            bpy.data.images.remove(img)
        tp.clear_file()

    def sheet(self):
        img = bpy.data.images[native_preview.IMAGE_NAME]
        w, h = img.size
        a = np.empty(w * h * 4, np.float32)
        img.pixels.foreach_get(a)
        return a.reshape(h, w, 4)[::-1]   # top row first

    def test_contact_sheet(self):
        job = native_preview.start_preview(bpy.context, sync=True)
        self.assertIsNone(job.error, job.error)
        self.assertTrue(job.done.is_set())
        self.assertIsNone(native_preview.current_job())   # the timer function finished it
        # 2 objects x 4 variants: blocks of 2 x 2 tiles of 48 px, side by side,
        # each tile with a label strip of 1 + (dummy slots) lines
        cols = 2
        lines = max(len(t.label) for t in job.tiles)
        label_h = lines * sp.FONT_HEIGHT + 2 * native_preview.LABEL_PAD
        width = 2 * cols * 48 + native_preview.GAP
        height = 2 * (48 + label_h)
        img = bpy.data.images[native_preview.IMAGE_NAME]
        self.assertEqual(tuple(img.size), (width, height))
        self.assertEqual(len(job.tiles), 8)
        self.assertEqual(bpy.context.scene.synthpipe_native.status.split(",")[0], "8 tiles")
        a = self.sheet()
        for t in job.tiles:
            tile = a[t.y:t.y + 48, t.x:t.x + 48, :3]
            self.assertGreater(float(tile.max()), 0.0, "tile %s #%d is black" % (t.label[0], t.index))
            self.assertTrue(np.isfinite(tile).all())
            label = a[t.y + 48:t.y + 48 + label_h, t.x:t.x + 48, :3]
            # the label strip: background and white glyph pixels
            self.assertTrue(np.isclose(label, native_preview.LABEL_FG[:3], atol=1e-3).all(-1).any())
            self.assertTrue(np.isclose(label, native_preview.LABEL_BG[:3]).all(-1).any())
        # tiles show the randomizer check's variants: labels and the native
        # sampler's materials agree with the preview plan
        rows = {r["index"]: r for r in job.report["rows"]}
        for t in job.tiles:
            obj = t.label[0].split(" #")[0]
            self.assertEqual(t.label[0], "%s #%d" % (obj, t.index))
            (mats,) = t.materials.values()
            for s, pos, m in rows[t.index]["choices"][obj]:
                if s.dummy and m is not None:
                    self.assertEqual(mats[s.name], m.id, (obj, t.index, s.name))
                    self.assertIn("%s: %s" % (s.name, m.name), t.label)

    def test_async_path_and_cancel(self):
        ref = native_preview.start_preview(bpy.context, sync=True)
        a = self.sheet().copy()
        job = native_preview.start_preview(bpy.context)   # a thread and a timer
        self.assertIsNotNone(job.thread)
        while native_preview.current_job() is not None:
            time.sleep(0.05)
            native_preview.tick()   # no event loop in background mode: drive the timer
        self.assertIsNone(job.error, job.error)
        self.assertFalse(job.cancelled.is_set())
        self.assertTrue(np.array_equal(self.sheet(), a), "threaded render differs")
        self.assertEqual(len(ref.tiles), len(job.tiles))
        # cancel: a long render stops (no bound on the time it takes)
        bpy.context.scene.synthpipe_native.spp = 100000
        try:
            job = native_preview.start_preview(bpy.context)
            time.sleep(0.5)
            self.assertFalse(job.done.is_set())
            self.assertEqual(bpy.ops.synthpipe.render_preview_cancel(), {'FINISHED'})
            job.thread.join()
            native_preview.tick()
            self.assertIsNone(native_preview.current_job())
            self.assertTrue(bpy.context.scene.synthpipe_native.status.startswith("cancelled"))
        finally:
            bpy.context.scene.synthpipe_native.spp = 4

    def test_operator_and_missing_module_message(self):
        self.assertEqual(bpy.ops.synthpipe.render_preview(), {'FINISHED'})
        job = native_preview.current_job()
        self.assertIsNotNone(job)
        job.thread.join(120)
        native_preview.tick()
        self.assertIsNone(native_preview.current_job())
        # without the module: the add-on still works, and the panel and the
        # operator say what is missing and how to build it
        saved = (native_preview._native, native_preview._native_error,
                 native_preview._candidates, sys.modules.pop("_synthpipe", None))
        try:
            native_preview._native = native_preview._native_error = None
            native_preview._candidates = lambda: []
            ok, msg = native_preview.native_status()
            self.assertFalse(ok)
            for what in ("_synthpipe", "scripts/build.sh", "python3-dev", "_native"):
                self.assertIn(what, msg)
            with self.assertRaises(RuntimeError) as cm:   # the operator's ERROR report
                bpy.ops.synthpipe.render_preview()
            self.assertIn("scripts/build.sh", str(cm.exception))
            self.assertIsNone(native_preview.current_job())
            # the rest of the add-on does not need it
            self.assertEqual(bpy.ops.synthpipe.preview_variants(), {'FINISHED'})
            self.assertEqual(bpy.ops.synthpipe.preview_remove(), {'FINISHED'})
        finally:
            (native_preview._native, native_preview._native_error,
             native_preview._candidates, mod) = saved
            if mod is not None:
                sys.modules["_synthpipe"] = mod

    def test_scenario_sample_mode(self):
        p = bpy.context.scene.synthpipe_native
        p.mode = 'SCENARIO'
        p.scenario_path = os.path.join(ROOT, "scenarios", "default.xml")
        p.scenario_index = 3
        bpy.context.scene.synthpipe.db_path = os.path.join(ROOT, "materials_db")
        try:
            job = native_preview.start_preview(bpy.context, sync=True)
            self.assertIsNone(job.error, job.error)
            scene = job.report["scene"]
            w, h = scene["image"]["width"], scene["image"]["height"]
            img = bpy.data.images[native_preview.IMAGE_NAME]
            self.assertEqual(img.size[0], w)
            self.assertEqual(img.size[1], h + job.label_h)
            # the tile is the module's render of that sample at the same spp
            db = sp.Database(os.path.join(ROOT, "materials_db"))
            ref = sp.Renderer(db).render(scene, width=w, height=h, spp=p.spp)
            want = np.frombuffer(ref.pixels(), np.float32).reshape(h, w, 4)[:, :, :3]
            self.assertTrue(np.array_equal(self.sheet()[:h, :, :3], want))
        finally:
            p.mode = 'GRID'
            bpy.context.scene.synthpipe.db_path = ""


class EffectsPreviewTest(unittest.TestCase):
    """Render preview with effects (Scene.synthpipe_native.effects / effect_amount)."""

    @classmethod
    def setUpClass(cls):
        cls.mats, cls.objs = tp.build_test_file()
        steel = cls.mats["steel"].synthpipe   # the fixed slot of Chair and TV
        steel.effects_own = True
        steel.effects = {'DIRT'}
        cls.steel = properties.material_db_id(cls.mats["steel"])
        tp.select(["Chair", "TV"])
        p = bpy.context.scene.synthpipe_native
        p.mode = 'GRID'
        p.tile_size = 48
        p.spp = 4
        bpy.context.scene.synthpipe.preview_count = 4

    @classmethod
    def tearDownClass(cls):
        p = bpy.context.scene.synthpipe_native
        p.effects = set()
        p.effect_amount = 0.5
        native_preview.shutdown()
        img = bpy.data.images.get(native_preview.IMAGE_NAME)
        if img is not None:
            bpy.data.images.remove(img)
        tp.clear_file()

    def render(self, effects, amount):
        p = bpy.context.scene.synthpipe_native
        p.effects = effects
        p.effect_amount = amount
        job = native_preview.start_preview(bpy.context, sync=True)
        self.assertIsNone(job.error, job.error)
        img = bpy.data.images[native_preview.IMAGE_NAME]
        w, h = img.size
        a = np.empty(w * h * 4, np.float32)
        img.pixels.foreach_get(a)
        return job, a.reshape(h, w, 4)[::-1].copy()   # top row first

    def test_default_is_none(self):
        p = bpy.context.scene.synthpipe_native
        prop = p.bl_rna.properties
        self.assertEqual(set(prop["effects"].default_flag), set())
        self.assertAlmostEqual(prop["effect_amount"].default, 0.5)
        self.assertEqual((prop["effect_amount"].hard_min, prop["effect_amount"].hard_max),
                         (0.0, 1.0))
        self.assertEqual(native_preview.effects_xml((), 0.5), "")

    def test_dirt_changes_the_tiles_not_the_materials(self):
        base_job, base = self.render(set(), 0.5)
        for t in base_job.tiles:
            self.assertEqual([v for v in t.effects.values() if v], [], t.label[0])
        dirty_job, dirty = self.render({'DIRT'}, 1.0)
        self.assertEqual(base.shape, dirty.shape)
        self.assertTrue(bpy.context.scene.synthpipe_native.status.endswith(", effects: dirt 1.00"),
                        bpy.context.scene.synthpipe_native.status)
        zero_job, zero = self.render({'DIRT'}, 0.0)
        self.assertTrue(np.array_equal(base, zero), "amount 0 differs from no effects")
        self.assertFalse(np.array_equal(base, dirty), "dirt at amount 1 changes nothing")
        on_steel = 0
        rows = {r["index"]: r for r in dirty_job.report["rows"]}
        for a, b, z in zip(base_job.tiles, dirty_job.tiles, zero_job.tiles):
            # the same tiles, the same materials drawn: the effects move no coordinate
            self.assertEqual((a.label, a.index, a.x, a.y), (b.label, b.index, b.x, b.y))
            self.assertEqual(a.materials, b.materials, a.label[0])
            self.assertEqual(a.materials, z.materials, a.label[0])
            obj = a.label[0].split(" #")[0]   # ... and they are the grid's (test_contact_sheet)
            (mats,) = b.materials.values()
            for s, pos, m in rows[b.index]["choices"][obj]:
                if s.dummy and m is not None:
                    self.assertEqual(mats[s.name], m.id, (obj, b.index, s.name))
            # dirt exactly where the database accepts it: the steel slots
            for obj, slots in b.materials.items():
                for slot, mid in slots.items():
                    want = ["dirt"] if mid == self.steel else []
                    self.assertEqual(b.effects[obj].get(slot, []), want, (a.label[0], slot))
                    self.assertEqual(z.effects[obj].get(slot, []), want, (a.label[0], slot))
                    on_steel += mid == self.steel
            ta = base[a.y:a.y + 48, a.x:a.x + 48, :3]
            tb = dirty[b.y:b.y + 48, b.x:b.x + 48, :3]
            self.assertFalse(np.array_equal(ta, tb), "dirt does not show on %s" % a.label[0])
            self.assertTrue(np.isfinite(tb).all())
        self.assertEqual(on_steel, len(base_job.tiles))   # one steel slot per tile
