# SPDX-License-Identifier: GPL-3.0-or-later
"""Support surfaces (issue 11, item 3): an empty marked *Support surface* below a model is
exported as the model's ``<support>`` (docs/format-database.md#support).

Oracles: the exported mesh itself (Add Support Surface covers the XY bounds of the
exported vertices at their top) and mathutils (the world corners of a hand-placed,
turned and scaled empty, moved into model space).  The export is checked with
``synthpipe check``; a scenario then stands objects on the exported surface.
"""

import math
import os
import shutil
import subprocess
import unittest
import xml.etree.ElementTree as ET

import bpy
import numpy as np
from mathutils import Matrix, Vector

from synthpipe import export, models, validate
from support import CLI, work_dir
from test_models import build_chair, exported, finish_roles, link


class SupportTest(unittest.TestCase):
    def setUp(self):
        self.tmp, self._rm = work_dir(self.id().split(".")[-1])

    def tearDown(self):
        if self._rm:
            shutil.rmtree(self.tmp, ignore_errors=True)

    def test_export_supports(self):
        root = build_chair()   # moved, turned 30 degrees about Z, scaled 1.5
        finish_roles(self)
        root.synthpipe.export = True
        root.synthpipe.semantic_class = "chair"
        bpy.context.view_layer.update()
        bpy.context.view_layer.objects.active = root
        self.assertEqual(bpy.ops.synthpipe.add_support(name="top"), {'FINISHED'})
        top = bpy.context.view_layer.objects.active
        self.assertTrue(top.synthpipe.support)
        self.assertEqual(top.parent, root)
        # a second one by hand on the back: turned 90 degrees about Z, 0.2 x 0.1
        back = bpy.data.objects["Back"]
        shelf = link(bpy.data.objects.new("Shelf marker", None))
        shelf.parent = back
        shelf.location = (0, -0.1, 0.1)
        shelf.rotation_euler = (0, 0, math.radians(90))
        shelf.scale = (0.2, 0.1, 1)
        shelf.empty_display_size = 0.5
        shelf.synthpipe.support = True
        shelf.synthpipe.db_id = "shelf"
        # not a support: an unmarked empty
        link(bpy.data.objects.new("Helper empty", None)).parent = root
        bpy.context.view_layer.update()
        probs = validate.problems(bpy.context.scene)
        self.assertEqual(validate.errors(probs), [], probs)
        db = os.path.join(self.tmp, "db")
        r = export.export_database(bpy.context.scene, db, log=lambda *a: None, cli=CLI,
                                   check=CLI is not None)
        if CLI is not None:
            self.assertEqual(r.check_status, 0, r.check_output)
        tris, _, spm, el = exported(db, "chair")
        sups = {s.get("name"): s for s in el.findall("support")}
        self.assertEqual(sorted(sups), ["shelf", "top"])
        # top: the exported vertices' XY bounds at their highest z
        pts = tris.reshape(-1, 3)
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        t = sups["top"]
        got = [float(v) for v in t.get("min").split() + t.get("max").split()] + [float(t.get("z"))]
        want = [lo[0], lo[1], hi[0], hi[1], hi[2]]
        np.testing.assert_allclose(got, want, atol=2e-5)
        # shelf: the corners of its square, world space minus the root's location
        m = shelf.matrix_world
        s = shelf.empty_display_size
        corners = [m @ Vector((x, y, 0)) - root.matrix_world.translation
                   for x in (-s, s) for y in (-s, s)]
        want = [min(c.x for c in corners), min(c.y for c in corners),
                max(c.x for c in corners), max(c.y for c in corners),
                sum(c.z for c in corners) / 4]
        h = sups["shelf"]
        got = [float(v) for v in h.get("min").split() + h.get("max").split()] + [float(h.get("z"))]
        np.testing.assert_allclose(got, want, atol=2e-6)
        if CLI is None:
            return
        # a scenario standing boxes on the chair's surfaces reads the export
        scen = os.path.join(self.tmp, "on-chair.xml")
        with open(scen, "w") as f:
            f.write('<?xml version="1.0" encoding="UTF-8"?>\n'
                    '<scenario format="1" name="on-chair">\n'
                    '  <sampling samples="4"/>\n'
                    '  <object name="chair"><model ids="chair"/>\n'
                    '    <place><rect min="-1 -1" max="1 1"/></place><material slot="*"/></object>\n'
                    '  <object name="other" max="2"><model ids="chair"/>\n'
                    '    <place><on object="chair"/></place><material slot="*"/></object>\n'
                    '</scenario>\n')
        out = os.path.join(self.tmp, "out")
        p = subprocess.run([CLI, "sample", scen, "--db", db, "--out", out],
                           capture_output=True, text=True)
        self.assertEqual(p.returncode, 0, p.stderr)
        scene = ET.parse(os.path.join(out, "scene_00000000.xml")).getroot()
        self.assertIsNotNone(scene.find("placement"))
