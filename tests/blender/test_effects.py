# SPDX-License-Identifier: GPL-3.0-or-later
"""Tests of the add-on's effect acceptance (docs/format-database.md#effect-acceptance):
the material's "Accepts effects" set and the classes' effects persist through save and
reload, are drawn in the panels, and are exported as <effects accept> and
<class effects>, which synthpipe check accepts.

Run by tests/blender/run.py inside Blender (the add-on is registered by it).
"""

import os
import subprocess
import xml.etree.ElementTree as ET

import bpy

from synthpipe import export, properties, ui
from test_addon_core import (CLI, DB_SRC, FakeLayout, TempDirTest, build_scene, check_summary,
                             finished, reset)


def parse(path):
    return ET.parse(path).getroot()


class TestEffectProperties(TempDirTest):
    def test_effect_list_order(self):
        self.assertEqual(properties.effect_list({'SCRATCHES', 'DIRT'}), "dirt scratches")
        self.assertEqual(properties.effect_list({'ICING', 'RUST', 'SCRATCHES', 'DIRT'}),
                         "dirt rust scratches icing")
        self.assertEqual(properties.effect_list(set()), "")

    def test_acceptance_persists_through_save_and_reload(self):
        reset()
        steel = finished("Steel", tags=["metal"])
        steel.synthpipe.effects_own = True
        steel.synthpipe.effects = {'RUST', 'SCRATCHES'}
        glass = finished("Glass", tags=["glass"])
        glass.synthpipe.effects_own = True          # an own, empty list: none
        finished("Oak", tags=["wood"])              # no list: the class decides
        sp = bpy.context.scene.synthpipe
        c = sp.classes.add()
        c.name, c.class_id, c.effects = "car", 6, {'DIRT', 'ICING'}
        c = sp.classes.add()
        c.name, c.class_id = "crate", 9
        path = os.path.join(self.tmp, "effects.blend")
        bpy.ops.wm.save_as_mainfile(filepath=path)
        reset()
        self.assertNotIn("Steel", bpy.data.materials)
        bpy.ops.wm.open_mainfile(filepath=path)
        m = bpy.data.materials
        self.assertTrue(m["Steel"].synthpipe.effects_own)
        self.assertEqual(m["Steel"].synthpipe.effects, {'RUST', 'SCRATCHES'})
        self.assertEqual(properties.material_effects(m["Steel"]), "rust scratches")
        self.assertTrue(m["Glass"].synthpipe.effects_own)
        self.assertEqual(m["Glass"].synthpipe.effects, set())
        self.assertEqual(properties.material_effects(m["Glass"]), "")
        self.assertFalse(m["Oak"].synthpipe.effects_own)
        self.assertIsNone(properties.material_effects(m["Oak"]))
        sp = bpy.context.scene.synthpipe
        self.assertEqual([(c.name, c.class_id, c.effects) for c in sp.classes],
                         [("car", 6, {'DIRT', 'ICING'}), ("crate", 9, set())])

    def draw(self, panel, **ctx):
        log = []
        fake = type("P", (), {})()
        fake.layout = FakeLayout(self, log)
        context = type("C", (), dict(scene=bpy.context.scene, **ctx))()
        panel.draw(fake, context)
        return log

    def test_material_panel_shows_acceptance(self):
        reset()
        bpy.context.scene.synthpipe.db_path = DB_SRC
        m = finished("Steel", tags=["metal"])
        log = self.draw(ui.SYNTHPIPE_PT_material, material=m, object=None)
        self.assertIn(("prop", "effects_own"), log)
        self.assertNotIn(("prop", "effects"), log)
        self.assertIn(("label", "Effects: those of the model's class"), log)
        m.synthpipe.effects_own = True
        log = self.draw(ui.SYNTHPIPE_PT_material, material=m, object=None)
        self.assertIn(("prop", "effects"), log)
        self.assertIn(("label", "Accepts (none)"), log)
        m.synthpipe.effects = {'RUST'}
        log = self.draw(ui.SYNTHPIPE_PT_material, material=m, object=None)
        self.assertIn(("label", "Accepts"), log)
        # the classes list draws each class's effects
        c = bpy.context.scene.synthpipe.classes.add()
        c.name = "car"
        rows = []
        ui.SYNTHPIPE_UL_classes.draw_item(None, None, FakeLayout(self, rows), None, c, 0,
                                          None, "", 0)
        self.assertIn(("prop", "effects"), rows)


class TestEffectExport(TempDirTest):
    def export(self, db, **kw):
        kw.setdefault("cli", CLI)
        kw.setdefault("check", CLI is not None)
        return export.export_database(bpy.context.scene, db, log=lambda *a: None, **kw)

    def test_export_writes_acceptance(self):
        things = build_scene(self.tmp)
        sp = bpy.context.scene.synthpipe
        chair = next(c for c in sp.classes if c.name == "chair")
        chair.effects = {'SCRATCHES', 'DIRT'}
        things["steel"].synthpipe.effects_own = True
        things["steel"].synthpipe.effects = {'RUST', 'SCRATCHES'}
        things["screen"].synthpipe.effects_own = True  # accept="": never an effect
        db = os.path.join(self.tmp, "db")
        r = self.export(db)
        steel = parse(os.path.join(db, "materials", "bumpy_steel.xml"))
        self.assertEqual(steel.find("effects").get("accept"), "rust scratches")
        screen = parse(os.path.join(db, "materials", "screen_glow.xml"))
        self.assertEqual(screen.find("effects").get("accept"), "")
        oak = parse(os.path.join(db, "materials", "oak.xml"))
        self.assertIsNone(oak.find("effects"))
        d = parse(os.path.join(db, "database.xml"))
        self.assertEqual([(c.get("name"), c.get("effects")) for c in d.findall("class")],
                         [("chair", "dirt scratches"), ("tv", None)])
        if CLI is None:
            self.skipTest("synthpipe program not found (set SYNTHPIPE_CLI)")
        self.assertEqual(r.check_status, 0, r.check_output)
        self.assertEqual(check_summary(r.check_output), (4, 2, 1, 2))

    def test_undeclared_class_keeps_database_effects(self):
        build_scene(self.tmp)
        sp = bpy.context.scene.synthpipe
        next(c for c in sp.classes if c.name == "tv").effects = {'ICING'}
        db = os.path.join(self.tmp, "db")
        self.export(db, check=False)
        sp.db_path = db
        # the tv class is no longer declared in the file: the database's id and effects stay
        sp.classes.remove(next(i for i, c in enumerate(sp.classes) if c.name == "tv"))
        r = self.export(db)
        d = parse(os.path.join(db, "database.xml"))
        self.assertEqual([(c.get("name"), c.get("id"), c.get("effects"))
                          for c in d.findall("class")],
                         [("chair", "1", None), ("tv", "2", "icing")])
        if CLI is None:
            self.skipTest("synthpipe program not found (set SYNTHPIPE_CLI)")
        self.assertEqual(r.check_status, 0, r.check_output)
        out = subprocess.run([CLI, "check", "--db", db], stdout=subprocess.PIPE,
                             stderr=subprocess.STDOUT, text=True)
        self.assertEqual(out.returncode, 0, out.stdout)
