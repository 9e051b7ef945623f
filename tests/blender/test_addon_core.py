# SPDX-License-Identifier: GPL-3.0-or-later
"""Tests of the add-on core: registration, properties, validation, export, meshes, CLI.

Run by tests/blender/run.py inside Blender (the add-on is registered by it).
The synthpipe program for the export checks comes from $SYNTHPIPE_CLI (set by
run.py --synthpipe, ctest passes it), else PATH, else build/synthpipe.
"""

import glob
import hashlib
import os
import re
import shutil
import struct
import subprocess
import sys
import tempfile
import unittest
import xml.etree.ElementTree as ET

import bpy

import synthpipe
from synthpipe import dbview, export, meshio, nodes, reference, safexml, validate
from support import ROOT, CLI, find_cli, reset, work_dir

DB_SRC = os.path.join(ROOT, "materials_db")
ALBEDO = os.path.join(DB_SRC, "textures", "wood_grain_albedo.png")
HDRI = os.path.join(DB_SRC, "hdri", "studio.exr")
CLI_SCRIPT = os.path.join(ROOT, "addon", "cli.py")
OLD_TIME = 1000000000  # 2001-09-09: mtimes set before an incremental export


def snapshot(root):
    """relpath -> (sha256, mtime_ns) of every file under root."""
    out = {}
    for dirpath, _, files in os.walk(root):
        for f in files:
            p = os.path.join(dirpath, f)
            with open(p, "rb") as fh:
                h = hashlib.sha256(fh.read()).hexdigest()
            out[os.path.relpath(p, root)] = (h, os.stat(p).st_mtime_ns)
    return out


def age(root):
    for dirpath, _, files in os.walk(root):
        for f in files:
            os.utime(os.path.join(dirpath, f), (OLD_TIME, OLD_TIME))


def principled(mat):
    mat.use_nodes = True
    return next(n for n in mat.node_tree.nodes if n.type == 'BSDF_PRINCIPLED')


def finished(name, tags=(), targets=(), color=(0.5, 0.5, 0.5), rough=0.5):
    m = bpy.data.materials.new(name)
    p = m.synthpipe
    p.role = 'FINISHED'
    p.universal = bool(tags)
    p.targeted = bool(targets)
    for t in tags:
        p.tags.add().name = t
    for t in targets:
        p.targets.add().name = t
    bsdf = principled(m)
    bsdf.inputs["Base Color"].default_value = tuple(color) + (1.0,)
    bsdf.inputs["Roughness"].default_value = rough
    m.use_fake_user = True
    return m


def dummy(name, tags=(), target=None):
    m = bpy.data.materials.new(name)
    p = m.synthpipe
    p.role = 'DUMMY'
    if target is not None:
        p.dummy_kind = 'TARGET'
        p.dummy_target = target
    else:
        p.dummy_kind = 'TAGS'
        for t in tags:
            p.dummy_tags.add().name = t
    m.use_fake_user = True
    return m


def normal_png(path):
    img = bpy.data.images.new("normal_src", 8, 8, alpha=False)
    img.colorspace_settings.name = 'Non-Color'
    img.pixels.foreach_set([0.5, 0.5, 1.0, 1.0] * 64)
    img.filepath_raw = path
    img.file_format = 'PNG'
    img.save()
    bpy.data.images.remove(img)


def add_cube(name, mats, smooth=False, bevel=False, faces_slot1=(0, 1)):
    bpy.ops.mesh.primitive_cube_add(size=1.0)
    obj = bpy.context.active_object
    obj.name = name
    obj.data.name = name
    for m in mats:
        obj.data.materials.append(m)
    for i, poly in enumerate(obj.data.polygons):
        poly.material_index = 1 if (len(mats) > 1 and i in faces_slot1) else 0
        poly.use_smooth = smooth
    if bevel:
        mod = obj.modifiers.new("Bevel", 'BEVEL')
        mod.width = 0.05
        mod.segments = 2
    return obj


def build_scene(tmp):
    """A small file: 4 finished materials (an image texture through a Mapping node, a
    normal map, emission, a 'both'), 3 dummies, 2 models, a world HDRI, 2 classes."""
    reset()
    scene = bpy.context.scene
    sp = scene.synthpipe
    for name, cid in (("chair", 1), ("tv", 2)):
        c = sp.classes.add()
        c.name, c.class_id = name, cid

    oak = finished("Oak", tags=["wood"], rough=0.55)
    tree = oak.node_tree
    bsdf = principled(oak)
    img = tree.nodes.new("ShaderNodeTexImage")
    img.image = bpy.data.images.load(ALBEDO)
    img.image.colorspace_settings.name = 'sRGB'
    mapping = tree.nodes.new("ShaderNodeMapping")
    mapping.inputs["Scale"].default_value = (2.0, 2.0, 1.0)
    mapping.inputs["Location"].default_value = (0.25, 0.5, 0.0)
    mapping.inputs["Rotation"].default_value = (0.0, 0.0, 0.5235987755982988)  # 30 degrees
    uv = tree.nodes.new("ShaderNodeUVMap")
    tree.links.new(uv.outputs["UV"], mapping.inputs["Vector"])
    tree.links.new(mapping.outputs["Vector"], img.inputs["Vector"])
    tree.links.new(img.outputs["Color"], bsdf.inputs["Base Color"])

    steel = finished("Bumpy Steel", tags=["metal"], rough=0.3)
    bsdf = principled(steel)
    bsdf.inputs["Metallic"].default_value = 1.0
    npath = os.path.join(tmp, "normal.png")
    normal_png(npath)
    tree = steel.node_tree
    nimg = tree.nodes.new("ShaderNodeTexImage")
    nimg.image = bpy.data.images.load(npath)
    nimg.image.colorspace_settings.name = 'Non-Color'
    nmap = tree.nodes.new("ShaderNodeNormalMap")
    nmap.inputs["Strength"].default_value = 0.75
    tree.links.new(nimg.outputs["Color"], nmap.inputs["Color"])
    tree.links.new(nmap.outputs["Normal"], bsdf.inputs["Normal"])

    screen = finished("Screen Glow", targets=["tv_screen"], color=(0.02, 0.02, 0.02), rough=0.1)
    bsdf = principled(screen)
    bsdf.inputs["Emission"].default_value = (0.25, 0.5, 1.0, 1.0)
    bsdf.inputs["Emission Strength"].default_value = 2.0

    rubber = finished("Rubber", tags=["rubber"], targets=["tv_screen"], color=(0.025,) * 3,
                      rough=0.8)

    seat = dummy("seat", tags=["wood", "fabric"])
    frame = dummy("frame", tags=["metal"])
    display = dummy("display", target="tv_screen")

    chair = add_cube("Chair", [seat, frame], bevel=True)
    chair.synthpipe.export = True
    chair.synthpipe.semantic_class = "chair"
    chair.synthpipe.tags.add().name = "indoor"
    tv = add_cube("TV", [display, rubber], smooth=False)
    tv.location = (3, 0, 0)
    tv.synthpipe.export = True
    tv.synthpipe.semantic_class = "tv"
    tv.synthpipe.pool = {'TRAIN', 'VAL'}

    world = bpy.data.worlds.new("Studio Day")
    world.use_nodes = True
    wt = world.node_tree
    env = wt.nodes.new("ShaderNodeTexEnvironment")
    env.image = bpy.data.images.load(HDRI)
    bg = next(n for n in wt.nodes if n.type == 'BACKGROUND')
    bg.inputs["Strength"].default_value = 1.5
    wt.links.new(env.outputs["Color"], bg.inputs["Color"])
    world["synthpipe_tags"] = "indoor studio"
    scene.world = world
    return dict(oak=oak, steel=steel, screen=screen, rubber=rubber, chair=chair, tv=tv,
                world=world)


SCENARIO = """<?xml version="1.0" encoding="UTF-8"?>
<scenario format="1" name="spm">
  <sampling samples="4" seed="1" sequence="sobol"/>
  <image width="32" height="24" spp="1"/>
  <object name="object">
    <model classes="chair tv"/>
    <material slot="*"/>
  </object>
  <camera>
    <azimuth><uniform min="0" max="360"/></azimuth>
    <elevation><fixed value="20"/></elevation>
    <distance><fixed value="3"/></distance>
    <target_z><fixed value="0"/></target_z>
    <fov><fixed value="40"/></fov>
  </camera>
</scenario>
"""


def parse(path):
    return ET.parse(path).getroot()


def check_summary(output):
    m = re.search(r"(\d+) materials, (\d+) models, (\d+) environments, (\d+) classes: ok", output)
    return tuple(int(x) for x in m.groups()) if m else None


class TempDirTest(unittest.TestCase):
    def setUp(self):
        self.tmp, self._rm = work_dir(self.id().split(".")[-1])
        export._write_hook = None

    def tearDown(self):
        export._write_hook = None
        if self._rm:
            shutil.rmtree(self.tmp, ignore_errors=True)


# --------------------------------------------------------------------------- registration


class TestRegistration(unittest.TestCase):
    def assert_registered(self, yes):
        for id_type in (bpy.types.Material, bpy.types.Object, bpy.types.Scene):
            self.assertEqual(hasattr(id_type, "synthpipe"), yes, id_type)
        for cls in synthpipe._core_classes():
            name = cls.__name__
            self.assertEqual(cls.is_registered, yes, name)
            if not issubclass(cls, bpy.types.PropertyGroup):  # panels, lists, operators
                found = getattr(bpy.types, name, None)
                self.assertEqual(found is not None, yes, name)
        self.assertEqual(hasattr(bpy.ops.synthpipe, "export") and
                         bpy.ops.synthpipe.export.idname() == "SYNTHPIPE_OT_export" and
                         "SYNTHPIPE_OT_export" in dir(bpy.types), yes)

    def test_register_unregister_twice(self):
        self.assert_registered(True)
        for _ in range(2):
            synthpipe.unregister()
            self.assert_registered(False)
            synthpipe.register()
            self.assert_registered(True)
        # registering again while registered starts from scratch, no duplicates
        synthpipe.register()
        self.assert_registered(True)
        reset()
        m = bpy.data.materials.new("m")
        m.synthpipe.tags.add().name = "wood"
        self.assertEqual(m.synthpipe.tags[0].name, "wood")

    def test_installs_and_enables_as_addon(self):
        # a fresh Blender with addon/ linked as <user scripts>/addons/synthpipe
        tmp, rm = work_dir("install")
        try:
            addons = os.path.join(tmp, "scripts", "addons")
            os.makedirs(addons)
            os.symlink(os.path.join(ROOT, "addon"), os.path.join(addons, "synthpipe"))
            script = os.path.join(tmp, "enable.py")
            with open(script, "w") as f:
                f.write("import bpy, addon_utils, sys\n"
                        "bpy.ops.preferences.addon_enable(module='synthpipe')\n"
                        "ok = addon_utils.check('synthpipe')[1] and "
                        "hasattr(bpy.types.Material, 'synthpipe')\n"
                        "bpy.ops.preferences.addon_disable(module='synthpipe')\n"
                        "ok = ok and not hasattr(bpy.types.Material, 'synthpipe')\n"
                        "bpy.ops.preferences.addon_enable(module='synthpipe')\n"
                        "ok = ok and hasattr(bpy.types.Scene, 'synthpipe')\n"
                        "print('ENABLED-OK' if ok else 'ENABLED-FAILED')\n"
                        "sys.exit(0 if ok else 1)\n")
            env = dict(os.environ, BLENDER_USER_SCRIPTS=os.path.join(tmp, "scripts"))
            r = subprocess.run([bpy.app.binary_path, "-b", "--factory-startup",
                                "--python-exit-code", "1", "-P", script],
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                               env=env, timeout=300)
            self.assertEqual(r.returncode, 0, r.stdout)
            self.assertIn("ENABLED-OK", r.stdout)
        finally:
            if rm:
                shutil.rmtree(tmp, ignore_errors=True)

    def test_bl_info_and_manifest(self):
        self.assertEqual(synthpipe.bl_info["name"], "synthpipe")
        self.assertEqual(synthpipe.bl_info["blender"], (3, 4, 0))
        self.assertEqual(synthpipe.bl_info["category"], "Import-Export")
        with open(os.path.join(ROOT, "addon", "blender_manifest.toml")) as f:
            text = f.read()
        self.assertIn('id = "synthpipe"', text)
        self.assertIn('type = "add-on"', text)
        self.assertIn('blender_version_min = "4.2.0"', text)
        version = ".".join(str(x) for x in synthpipe.bl_info["version"])
        self.assertIn('version = "%s"' % version, text)

    def test_missing_optional_module_reported_not_fatal(self):
        # a broken preview module must not stop register(); it is reported
        name = "synthpipe.preview"
        saved = sys.modules.get(name)
        broken = type(sys)("synthpipe.preview")

        class Bad:  # not a bpy type: register_class raises
            pass
        broken.classes = (Bad,)
        sys.modules[name] = broken
        try:
            synthpipe.unregister()
            synthpipe.register()
            self.assertTrue(hasattr(bpy.types.Material, "synthpipe"))
            self.assertIn("preview", [m for m, _ in synthpipe.optional_errors()])
        finally:
            if saved is not None:
                sys.modules[name] = saved
            else:
                del sys.modules[name]
            synthpipe.unregister()
            synthpipe.register()


# --------------------------------------------------------------------------- properties


class TestProperties(TempDirTest):
    def test_tags_persist_through_save_and_reload(self):
        reset()
        m = finished("Oak Planks", tags=["wood", "furniture"])
        m.synthpipe.pool = {'TRAIN', 'TEST'}
        m.synthpipe.db_id = "oak_custom"
        t = finished("Screen", targets=["tv_screen"])
        d = dummy("seat", tags=["wood"])
        d2 = dummy("display", target="tv_screen")
        bpy.ops.mesh.primitive_cube_add()
        o = bpy.context.active_object
        o.name = "Chair"
        o.data.materials.append(d)
        o.synthpipe.export = True
        o.synthpipe.semantic_class = "chair"
        o.synthpipe.tags.add().name = "indoor"
        c = bpy.context.scene.synthpipe.classes.add()
        c.name, c.class_id = "chair", 7
        bpy.context.scene.synthpipe.db_path = "//db"
        path = os.path.join(self.tmp, "tags.blend")
        bpy.ops.wm.save_as_mainfile(filepath=path)
        reset()
        self.assertNotIn("Oak Planks", bpy.data.materials)
        bpy.ops.wm.open_mainfile(filepath=path)
        m = bpy.data.materials["Oak Planks"]
        self.assertEqual([x.name for x in m.synthpipe.tags], ["wood", "furniture"])
        self.assertEqual(m.synthpipe.pool, {'TRAIN', 'TEST'})
        self.assertEqual(m.synthpipe.db_id, "oak_custom")
        self.assertTrue(m.synthpipe.universal)
        self.assertFalse(m.synthpipe.targeted)
        t = bpy.data.materials["Screen"]
        self.assertEqual([x.name for x in t.synthpipe.targets], ["tv_screen"])
        self.assertEqual(bpy.data.materials["seat"].synthpipe.role, 'DUMMY')
        self.assertEqual([x.name for x in bpy.data.materials["seat"].synthpipe.dummy_tags],
                         ["wood"])
        d2 = bpy.data.materials["display"].synthpipe
        self.assertEqual((d2.dummy_kind, d2.dummy_target), ('TARGET', "tv_screen"))
        o = bpy.data.objects["Chair"]
        self.assertTrue(o.synthpipe.export)
        self.assertEqual(o.synthpipe.semantic_class, "chair")
        self.assertEqual([x.name for x in o.synthpipe.tags], ["indoor"])
        sp = bpy.context.scene.synthpipe
        self.assertEqual([(c.name, c.class_id) for c in sp.classes], [("chair", 7)])
        self.assertEqual(sp.db_path, "//db")

    def test_slug_and_ids(self):
        from synthpipe.properties import slug, material_db_id
        self.assertEqual(slug("Oak Planks.001"), "oak_planks_001")
        self.assertEqual(slug("  Café  au lait "), "cafe_au_lait")
        self.assertEqual(slug("***"), "item")
        reset()
        m = bpy.data.materials.new("Red Car-Paint")
        self.assertEqual(material_db_id(m), "red_car_paint")
        m.synthpipe.db_id = "paint.red"
        self.assertEqual(material_db_id(m), "paint.red")

    def test_tag_operators_and_suggestions(self):
        reset()
        m = finished("Oak", tags=["wood"])
        bpy.context.scene.synthpipe.db_path = DB_SRC
        r = bpy.ops.synthpipe.tag_add(which='MATERIAL_TAGS', name="furniture", id_name="Oak")
        self.assertEqual(r, {'FINISHED'})
        self.assertEqual([t.name for t in m.synthpipe.tags], ["wood", "furniture"])
        bpy.ops.synthpipe.tag_add(which='MATERIAL_TAGS', name="wood", id_name="Oak")  # no dup
        self.assertEqual(len(m.synthpipe.tags), 2)
        bpy.ops.synthpipe.tag_remove(which='MATERIAL_TAGS', index=0, id_name="Oak")
        self.assertEqual([t.name for t in m.synthpipe.tags], ["furniture"])
        d = dummy("seat", tags=["sofa_fabric"])
        tags = validate.suggestions("tags", bpy.context)
        self.assertIn("furniture", tags)        # this file
        self.assertIn("sofa_fabric", tags)      # this file, a dummy
        self.assertIn("car_paint", tags)        # the database at db_path
        self.assertIn("tv_screen", validate.suggestions("targets", bpy.context))
        self.assertIn("chair", validate.suggestions("classes", bpy.context))
        # the StringProperty search callbacks use the same lists
        found = synthpipe.properties._tag_search(m.synthpipe.tags[0], bpy.context, "furn")
        self.assertEqual(found, ["furniture"])
        self.assertTrue(d.synthpipe.dummy_tags[0].name)

    def test_doctype_refused(self):
        with self.assertRaises(safexml.XMLRefused):
            safexml.parse_xml_bytes(b'<?xml version="1.0"?><!DOCTYPE x [<!ENTITY a "b">]>'
                                     b'<material id="x" kind="fixed">&a;</material>')
        db = os.path.join(self.tmp, "db")
        os.makedirs(os.path.join(db, "materials"))
        with open(os.path.join(db, "database.xml"), "w") as f:
            f.write('<database format="1" name="x"><class name="a" id="1"/></database>')
        with open(os.path.join(db, "materials", "evil.xml"), "w") as f:
            f.write('<!DOCTYPE m [<!ENTITY e SYSTEM "file:///etc/passwd">]>'
                    '<material id="e" kind="universal" tags="&e;"/>')
        ref = reference.read_db(db)
        self.assertEqual(ref.classes, {"a": 1})
        self.assertEqual(ref.materials, [])
        self.assertTrue(any("DOCTYPE" in e for e in ref.errors))


# --------------------------------------------------------------------------- panels


class FakeLayout:
    """Records a panel's drawing; checks that every drawn property exists."""

    def __init__(self, test, log):
        self.test, self.log = test, log

    ICONS = set(bpy.types.UILayout.bl_rna.functions["label"].parameters["icon"]
                .enum_items.keys())

    def __getattr__(self, name):
        return self._checked(self._method(name))

    def _checked(self, fn):
        def call(*a, **k):
            if "icon" in k:
                self.test.assertIn(k["icon"], self.ICONS)
            return fn(*a, **k)
        return call

    def _method(self, name):
        if name in ("row", "column", "box", "split", "column_flow", "grid_flow"):
            return lambda *a, **k: FakeLayout(self.test, self.log)
        if name == "prop":
            def prop(data, attr, **k):
                self.test.assertIn(attr, data.bl_rna.properties.keys(), attr)
                self.log.append(("prop", attr))
            return prop
        if name == "template_list":
            def tl(list_type, list_id, data, coll, active_data, active, **k):
                self.test.assertIsNotNone(getattr(bpy.types, list_type, None), list_type)
                self.test.assertIn(coll, data.bl_rna.properties.keys())
                self.test.assertIn(active, active_data.bl_rna.properties.keys())
                self.log.append(("list", coll))
            return tl
        if name == "operator":
            def op(idname, **k):
                mod, fn = idname.split(".")
                rna = getattr(getattr(bpy.ops, mod), fn).get_rna_type()
                self.log.append(("op", idname))
                return FakeOp(self.test, rna)
            return op
        if name == "label":
            return lambda text="", **k: self.log.append(("label", text))
        return lambda *a, **k: None

    def __setattr__(self, name, value):
        object.__setattr__(self, name, value)


class FakeOp:
    def __init__(self, test, rna):
        object.__setattr__(self, "_test", test)
        object.__setattr__(self, "_rna", rna)

    def __setattr__(self, name, value):
        self._test.assertIn(name, self._rna.properties.keys(), name)


class TestPanels(TempDirTest):
    def draw(self, panel, **ctx):
        log = []
        fake = type("P", (), {})()
        fake.layout = FakeLayout(self, log)
        context = type("C", (), dict(scene=bpy.context.scene, **ctx))()
        if hasattr(panel, "poll"):
            self.assertTrue(panel.poll(context))
        panel.draw(fake, context)
        return log

    def test_panels_draw_and_show_problems_where_they_are(self):
        things = build_scene(self.tmp)
        from synthpipe import ui
        bpy.context.scene.synthpipe.db_path = DB_SRC
        bad = finished("Lonely", targets=["nowhere"])
        log = self.draw(ui.SYNTHPIPE_PT_material, material=bad, object=None)
        self.assertIn(("list", "targets"), log)
        self.assertTrue(any(k == "label" and "nowhere" in t for k, t in log))
        log = self.draw(ui.SYNTHPIPE_PT_material, material=things["oak"], object=None)
        self.assertIn(("list", "tags"), log)
        glass = dummy("glassy", tags=["glass"])
        log = self.draw(ui.SYNTHPIPE_PT_material, material=glass, object=None)
        self.assertIn(("list", "dummy_tags"), log)
        self.assertTrue(any(k == "label" and "no universal material" in t for k, t in log))
        things["chair"].data.materials.append(glass)
        things["chair"].synthpipe.semantic_class = ""
        log = self.draw(ui.SYNTHPIPE_PT_object, object=things["chair"], material=None)
        labels = [t for k, t in log if k == "label"]
        self.assertTrue(any("without a semantic class" in t for t in labels), labels)
        self.assertTrue(any("glass" in t for t in labels), labels)
        log = self.draw(ui.SYNTHPIPE_PT_scene, object=None, material=None)
        self.assertIn(("op", "synthpipe.export"), log)
        self.assertIn(("list", "classes"), log)
        m = finished("Noisy", tags=["wood"])
        ao = m.node_tree.nodes.new("ShaderNodeAmbientOcclusion")   # not supported, bakeable
        m.node_tree.links.new(ao.outputs["Color"], principled(m).inputs["Base Color"])
        log = self.draw(ui.SYNTHPIPE_PT_material, material=m, object=None)
        self.assertIn(("op", "synthpipe.bake_unsupported"), log)
        self.assertIn(("list", "exposed"), log)
        self.assertIn(("op", "synthpipe.expose_add"), log)
        self.assertIn(("prop", "palette_input"), log)


# --------------------------------------------------------------------------- validation


class TestValidation(unittest.TestCase):
    def codes(self, probs, id_name=None):
        return {p.code for p in probs if id_name is None or p.id_name == id_name}

    def test_each_problem_kind(self):
        reset()
        finished("Oak", tags=["wood"])
        finished("NoTags", tags=[])
        bpy.data.materials["NoTags"].synthpipe.universal = True
        t = finished("NoTargets")
        t.synthpipe.targeted = True
        finished("Screen", targets=["tv_screen", "billboard"])
        a = finished("Dup A", tags=["wood"])
        b = finished("Dup B", tags=["wood"])
        a.synthpipe.db_id = b.synthpipe.db_id = "dup"
        glass = dummy("glassy", tags=["glass"])
        disp = dummy("display", target="tv_screen")
        o = add_cube("Thing", [glass, disp])
        o.synthpipe.export = True           # no class
        o2 = add_cube("Other", [dummy("woody", tags=["wood"])])
        o2.synthpipe.export = True
        o2.synthpipe.semantic_class = "crate"
        probs = validate.problems(bpy.context.scene)
        self.assertIn('SLOT_UNFILLABLE', self.codes(probs, "glassy"))
        self.assertIn('UNIVERSAL_NO_TAGS', self.codes(probs, "NoTags"))
        self.assertIn('TARGETED_NO_TARGETS', self.codes(probs, "NoTargets"))
        unused = [p for p in probs if p.code == 'TARGET_UNUSED']
        self.assertEqual([(p.id_name, p.severity) for p in unused], [("Screen", 'WARNING')])
        self.assertIn("billboard", unused[0].message)
        self.assertIn('NO_CLASS', self.codes(probs, "Thing"))
        self.assertNotIn('NO_CLASS', self.codes(probs, "Other"))
        self.assertEqual({p.id_name for p in probs if p.code == 'DUPLICATE_ID'},
                         {"Dup A", "Dup B"})
        self.assertNotIn('SLOT_UNFILLABLE', self.codes(probs, "display"))
        self.assertNotIn('SLOT_UNFILLABLE', self.codes(probs, "woody"))
        # where the UI shows them
        self.assertIn('SLOT_UNFILLABLE',
                      {p.code for p in validate.problems_of_object(probs, o)})
        self.assertIn('NO_CLASS', {p.code for p in validate.problems_of_object(probs, o)})
        self.assertEqual(validate.problems_of_material(probs, bpy.data.materials["Oak"]), [])
        # the candidates follow the rule, in id order
        view = dbview.collect(bpy.context.scene)
        self.assertEqual([m.id for m in dbview.slot_candidates(
            view, dbview.dummy_slot(bpy.data.materials["woody"]))], ["dup", "dup", "oak"])

    def test_duplicate_model_ids_and_empty_slot(self):
        reset()
        finished("Oak", tags=["wood"])
        d = dummy("woody", tags=["wood"])
        a = add_cube("A", [d])
        b = add_cube("B", [d])
        for o in (a, b):
            o.synthpipe.export = True
            o.synthpipe.semantic_class = "crate"
            o.synthpipe.db_id = "same"
        b.data.materials.append(None)
        probs = validate.problems(bpy.context.scene)
        self.assertEqual({p.id_name for p in probs if p.code == 'DUPLICATE_ID'}, {"A", "B"})
        self.assertIn('EMPTY_SLOT', {p.code for p in probs if p.id_name == "B"})


# --------------------------------------------------------------------------- export


class TestExport(TempDirTest):
    def export(self, db, **kw):
        kw.setdefault("cli", CLI)
        kw.setdefault("check", CLI is not None)
        return export.export_database(bpy.context.scene, db, log=lambda *a: None, **kw)

    def test_export_small_scene_and_check(self):
        build_scene(self.tmp)
        db = os.path.join(self.tmp, "db")
        r = self.export(db)
        self.assertEqual(r.counts, dict(materials=4, models=2, environments=1, classes=2))
        if CLI is None:
            self.skipTest("synthpipe program not found (set SYNTHPIPE_CLI)")
        self.assertEqual(r.check_status, 0, r.check_output)
        self.assertEqual(check_summary(r.check_output), (4, 2, 1, 2))
        out = subprocess.run([CLI, "check", "--db", db], stdout=subprocess.PIPE,
                             stderr=subprocess.STDOUT, text=True)
        self.assertEqual(out.returncode, 0, out.stdout)
        self.assertEqual(check_summary(out.stdout), (4, 2, 1, 2))
        self.assertEqual(sorted(os.listdir(os.path.join(db, "materials"))),
                         ["bumpy_steel.xml", "oak.xml", "rubber.xml", "screen_glow.xml"])
        # the texture through a Mapping node
        oak = parse(os.path.join(db, "materials", "oak.xml"))
        self.assertEqual((oak.get("kind"), oak.get("tags"), oak.get("name")),
                         ("universal", "wood", "Oak"))
        tex = oak.find("base_color/texture")
        self.assertEqual(tex.get("file"), "textures/wood_grain_albedo.png")
        self.assertEqual(tex.get("colorspace"), "srgb")
        self.assertEqual(tex.get("scale"), "2 2")
        self.assertEqual(tex.get("offset"), "0.25 0.5")
        self.assertEqual(tex.get("rotation"), "30")
        self.assertIsNone(oak.find("base_color").get("value"))
        self.assertEqual(oak.find("roughness").get("value"), "0.55")
        with open(ALBEDO, "rb") as a, open(os.path.join(db, tex.get("file")), "rb") as b:
            self.assertEqual(a.read(), b.read())
        # the normal map
        steel = parse(os.path.join(db, "materials", "bumpy_steel.xml"))
        n = steel.find("normal")
        self.assertEqual(n.get("strength"), "0.75")
        self.assertEqual(n.find("texture").get("colorspace"), "linear")
        self.assertEqual(n.find("texture").get("file"), "textures/normal.png")
        self.assertEqual(steel.find("metallic").get("value"), "1")
        # emission and kinds
        scr = parse(os.path.join(db, "materials", "screen_glow.xml"))
        self.assertEqual((scr.get("kind"), scr.get("targets")), ("targeted", "tv_screen"))
        self.assertEqual(scr.find("emission").get("color"), "0.25 0.5 1")
        self.assertEqual(scr.find("emission").get("strength"), "2")
        rub = parse(os.path.join(db, "materials", "rubber.xml"))
        self.assertEqual((rub.get("kind"), rub.get("tags"), rub.get("targets")),
                         ("both", "rubber", "tv_screen"))
        # models: slot i = material slot i; dummies and a fixed slot
        chair = parse(os.path.join(db, "models", "chair.xml"))
        self.assertEqual(chair.get("class"), "chair")
        self.assertEqual(chair.get("tags"), "indoor")
        self.assertEqual(chair.find("mesh").get("file"), "meshes/chair.spm")
        self.assertEqual([(s.get("name"), s.get("tags")) for s in chair.findall("slot")],
                         [("seat", "fabric wood"), ("frame", "metal")])
        tv = parse(os.path.join(db, "models", "tv.xml"))
        self.assertEqual(tv.get("pool"), "train val")
        self.assertEqual([(s.get("name"), s.get("target"), s.get("material"))
                          for s in tv.findall("slot")],
                         [("display", "tv_screen", None), ("rubber", None, "rubber")])
        # environment
        env = parse(os.path.join(db, "environments", "studio_day.xml"))
        self.assertEqual((env.get("file"), env.get("intensity"), env.get("tags")),
                         ("hdri/studio.exr", "1.5", "indoor studio"))
        with open(HDRI, "rb") as a, open(os.path.join(db, "hdri", "studio.exr"), "rb") as b:
            self.assertEqual(a.read(), b.read())
        # database.xml
        d = parse(os.path.join(db, "database.xml"))
        self.assertEqual(d.get("format"), "1")
        self.assertEqual([(c.get("name"), c.get("id")) for c in d.findall("class")],
                         [("chair", "1"), ("tv", "2")])
        self.assertIn("exporter", [m.get("key") for m in d.findall("meta")])
        self.assertEqual([p for p in os.listdir(self.tmp) if ".new-" in p or ".old-" in p], [])

    def test_spm_layout(self):
        build_scene(self.tmp)
        db = os.path.join(self.tmp, "db")
        self.export(db, check=False)
        for name, slots_expected in (("chair", 2), ("tv", 2)):
            with open(os.path.join(db, "meshes", name + ".spm"), "rb") as f:
                data = f.read()
            self.assertEqual(data[:8], b"SPMESH1\0")
            version, flags, V, T, S = struct.unpack_from("<5I", data, 8)
            self.assertEqual((version, flags, S), (1, 3, slots_expected))
            size = 28 + V * (12 + 12 + 8) + 14 * T + 2 * (T % 2)
            self.assertEqual(len(data), size)
            off = 28 + V * 32
            idx = struct.unpack_from("<%dI" % (3 * T), data, off)
            self.assertLess(max(idx), V)
            self.assertEqual(len(set(idx)), V)  # every vertex is used
            slots = struct.unpack_from("<%dH" % T, data, off + 12 * T)
            self.assertEqual(set(slots), {0, 1})
            if T % 2:
                self.assertEqual(data[-2:], b"\0\0")
        # the tv is a flat cube: 24 vertices (split by normals), 12 triangles; faces 0
        # and 1 (4 triangles) use slot 1; the chair has its bevel modifier applied
        with open(os.path.join(db, "meshes", "tv.spm"), "rb") as f:
            data = f.read()
        _, _, V, T, _ = struct.unpack_from("<5I", data, 8)
        self.assertEqual((V, T), (24, 12))
        slots = struct.unpack_from("<12H", data, 28 + V * 32 + 12 * T)
        self.assertEqual(sum(1 for s in slots if s == 1), 4)
        with open(os.path.join(db, "meshes", "chair.spm"), "rb") as f:
            _, _, V, T, _ = struct.unpack_from("<5I", f.read(), 8)
        self.assertGreater(T, 12)
        if CLI is None:
            return
        # the renderer's loader (sp__mesh_load) reads the meshes: sample and render a
        # scene of each model
        scenario = os.path.join(self.tmp, "scenario.xml")
        with open(scenario, "w") as f:
            f.write(SCENARIO)
        scenes, images = os.path.join(self.tmp, "scenes"), os.path.join(self.tmp, "images")
        for cmd in ([CLI, "sample", scenario, "--db", db, "--out", scenes, "--quiet"],
                    [CLI, "render", scenes, "--db", db, "--out", images, "--spp", "1",
                     "--threads", "2", "--quiet"]):
            r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                               timeout=300)
            self.assertEqual(r.returncode, 0, r.stdout)
        rendered = {}
        for path in glob.glob(os.path.join(scenes, "scene_*.xml")):
            model = parse(path).find(".//object").get("model")
            rendered[model] = path
        self.assertEqual(set(rendered), {"chair", "tv"})
        self.assertEqual(len(glob.glob(os.path.join(images, "scene_????????.png"))), 4)

    def test_mesh_vertex_splitting(self):
        reset()
        m = finished("Oak", tags=["wood"])
        smooth = add_cube("Smooth", [m], smooth=True)
        while smooth.data.uv_layers:
            smooth.data.uv_layers.remove(smooth.data.uv_layers[0])
        dg = bpy.context.evaluated_depsgraph_get()
        pos, nrm, uvs, idx, slots = meshio.mesh_arrays(smooth, dg, 1)
        self.assertEqual((len(pos), len(idx)), (8, 12))  # shared corners
        self.assertIsNone(uvs)
        import numpy as np
        lengths = np.linalg.norm(nrm, axis=1)
        self.assertTrue(np.allclose(lengths, 1.0, atol=1e-5))
        # positions point the same way as the smooth normals on a cube
        self.assertTrue(np.all(np.sum(pos * nrm, axis=1) > 0))
        flat = add_cube("Flat", [m], smooth=False)
        pos, nrm, uvs, idx, slots = meshio.mesh_arrays(flat, dg, 1)
        self.assertEqual((len(pos), len(idx)), (24, 12))
        self.assertIsNotNone(uvs)
        # counter-clockwise seen from the front: geometric normal == vertex normal
        p = pos[idx]
        ng = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
        self.assertTrue(np.all(np.sum(ng * nrm[idx[:, 0]], axis=1) > 0))

    def test_mesh_normals_numpy_and_deterministic(self):
        """Without auto smooth or custom normals the corner normals are computed in numpy
        (Blender 3.x sums its vertex normals in threads, in no fixed order): they match
        Blender's, and two exports of one mesh give the same bytes."""
        import numpy as np
        reset()
        m = finished("Oak", tags=["wood"])
        cases = []
        # all quads (the fast path), smooth
        bpy.ops.mesh.primitive_grid_add(x_subdivisions=120, y_subdivisions=120, size=2.0)
        grid = bpy.context.active_object
        me = grid.data
        co = np.empty(len(me.vertices) * 3, dtype=np.float32)
        me.vertices.foreach_get("co", co)
        co = co.reshape(-1, 3)
        co[:, 2] = 0.1 * np.sin(5 * co[:, 0]) * np.cos(4 * co[:, 1])
        me.vertices.foreach_set("co", co.ravel())
        me.update()
        me.polygons.foreach_set("use_smooth", np.ones(len(me.polygons), dtype=bool))
        cases.append(grid)
        # mixed triangles, quads and n-gons (the general path), smooth and flat faces
        bpy.ops.mesh.primitive_cone_add(vertices=24, radius1=1.0, radius2=0.4, depth=1.5)
        cone = bpy.context.active_object
        sm = np.array([i % 3 != 0 for i in range(len(cone.data.polygons))])
        cone.data.polygons.foreach_set("use_smooth", sm)
        cases.append(cone)
        bpy.ops.mesh.primitive_uv_sphere_add(segments=32, ring_count=16)
        sphere = bpy.context.active_object
        sphere.data.polygons.foreach_set("use_smooth", np.ones(len(sphere.data.polygons), bool))
        cases.append(sphere)
        dg = bpy.context.evaluated_depsgraph_get()
        for obj in cases:
            obj.data.materials.append(m)
            mesh = obj.evaluated_get(dg).to_mesh()
            try:
                self.assertTrue(meshio._plain_normals(mesh))
                mesh.calc_loop_triangles()
                co = np.empty(len(mesh.vertices) * 3, dtype=np.float32)
                mesh.vertices.foreach_get("co", co)
                lv = np.empty(len(mesh.loops), dtype=np.int32)
                mesh.loops.foreach_get("vertex_index", lv)
                ours = meshio._numpy_corner_normals(mesh, co.reshape(-1, 3), lv)
                theirs = meshio._blender_corner_normals(mesh, len(mesh.loops))
                self.assertLess(float(np.abs(ours - theirs).max()), 2e-5, obj.name)
            finally:
                obj.evaluated_get(dg).to_mesh_clear()
            a = meshio.spm_bytes(*self._spm_args(meshio.mesh_arrays(obj, dg, 1)))
            for _ in range(3):
                b = meshio.spm_bytes(*self._spm_args(meshio.mesh_arrays(obj, dg, 1)))
                self.assertEqual(a, b, obj.name)

    @staticmethod
    def _spm_args(arrays):
        pos, nrm, uvs, idx, slots = arrays
        return pos, idx, slots, 1, nrm, uvs

    def test_interrupted_export_leaves_old_database(self):
        things = build_scene(self.tmp)
        db = os.path.join(self.tmp, "db")
        self.export(db, check=False)
        before = snapshot(db)
        principled(things["oak"]).inputs["Roughness"].default_value = 0.9
        principled(things["steel"]).inputs["Roughness"].default_value = 0.1
        calls = []

        def hook(rel, i, total):
            calls.append(rel)
            if i >= total // 2:
                raise KeyboardInterrupt("simulated interruption after %d of %d files"
                                        % (i, total))
        export._write_hook = hook
        with self.assertRaises(KeyboardInterrupt):
            self.export(db, check=False)
        export._write_hook = None
        self.assertGreater(len(calls), 3)
        self.assertEqual(snapshot(db), before)
        self.assertEqual([p for p in os.listdir(self.tmp) if ".new-" in p], [])
        # a new tree left by a killed export (dead pid) is cleaned by the next export
        stray = os.path.join(self.tmp, "db.new-999999999-abc")
        os.makedirs(stray)
        r = self.export(db, check=False)
        self.assertIn("materials/oak.xml", r.written)
        self.assertFalse(os.path.exists(stray))

    def test_recover_after_crash_between_renames(self):
        build_scene(self.tmp)
        db = os.path.join(self.tmp, "db")
        self.export(db, check=False)
        before = snapshot(db)
        os.rename(db, db + ".old-999999999-xyz")
        r = self.export(db, check=False)
        self.assertTrue(r.up_to_date)
        self.assertEqual(snapshot(db), before)

    def test_incremental_export_keeps_unchanged_files(self):
        things = build_scene(self.tmp)
        db = os.path.join(self.tmp, "db")
        self.export(db, check=False)
        age(db)
        before = snapshot(db)
        ino = os.stat(os.path.join(db, "meshes", "chair.spm")).st_ino
        r = self.export(db)
        self.assertTrue(r.up_to_date, r.written)
        self.assertEqual(snapshot(db), before)
        # one change: only that file is written
        principled(things["oak"]).inputs["Roughness"].default_value = 0.7
        r = self.export(db)
        self.assertEqual(r.written, ["materials/oak.xml"])
        self.assertEqual(r.removed, [])
        after = snapshot(db)
        self.assertEqual(set(after), set(before))
        for rel, (h, mtime) in after.items():
            if rel == os.path.join("materials", "oak.xml"):
                self.assertNotEqual(h, before[rel][0])
                self.assertNotEqual(mtime, OLD_TIME * 10**9)
            else:
                self.assertEqual((h, mtime), before[rel], rel)
        self.assertEqual(os.stat(os.path.join(db, "meshes", "chair.spm")).st_ino, ino)
        self.assertEqual(parse(os.path.join(db, "materials", "oak.xml"))
                         .find("roughness").get("value"), "0.7")
        if CLI is not None:
            self.assertEqual(r.check_status, 0, r.check_output)
        # a removed model: its files go, README-like files stay
        with open(os.path.join(db, "NOTES.txt"), "w") as f:
            f.write("kept")
        things["tv"].synthpipe.export = False
        r = self.export(db, check=False)
        self.assertEqual(sorted(r.removed), ["meshes/tv.spm", "models/tv.xml"])
        self.assertTrue(os.path.isfile(os.path.join(db, "NOTES.txt")))

    def test_only_materials_keeps_models(self):
        things = build_scene(self.tmp)
        db = os.path.join(self.tmp, "db")
        self.export(db, check=False)
        age(db)
        before = snapshot(db)
        things["chair"].synthpipe.export = False   # ignored: models are out of scope
        principled(things["rubber"]).inputs["Roughness"].default_value = 0.95
        r = self.export(db, scope={'MATERIALS'})
        self.assertEqual(r.written, ["materials/rubber.xml"])
        after = snapshot(db)
        for rel in ("models/chair.xml", "meshes/chair.spm", "environments/studio_day.xml",
                    "hdri/studio.exr"):
            self.assertEqual(after[rel], before[rel])
        if CLI is not None:
            self.assertEqual(r.check_status, 0, r.check_output)
        # removing the only metal material would leave the kept chair's 'frame' slot empty
        things["steel"].synthpipe.tags[0].name = "steel"
        with self.assertRaises(export.ExportError) as cm:
            self.export(db, scope={'MATERIALS'})
        self.assertIn("metal", cm.exception.details())
        self.assertEqual(snapshot(db), after)

    def test_refuses_non_database_folder(self):
        build_scene(self.tmp)
        d = os.path.join(self.tmp, "home")
        os.makedirs(d)
        with open(os.path.join(d, "precious.txt"), "w") as f:
            f.write("x")
        with self.assertRaises(export.ExportError):
            self.export(d, check=False)
        self.assertEqual(os.listdir(d), ["precious.txt"])

    def test_validation_errors_stop_export(self):
        build_scene(self.tmp)
        bpy.data.objects["TV"].synthpipe.semantic_class = ""
        db = os.path.join(self.tmp, "db")
        with self.assertRaises(export.ExportError) as cm:
            self.export(db, check=False)
        self.assertIn("TV", cm.exception.details())
        self.assertFalse(os.path.exists(db))


class TestUnsupported(TempDirTest):
    def ao_material(self):
        """Ambient Occlusion (not supported by the renderer) on the Base Color, a Noise
        Texture (supported) through a Math node on the Roughness."""
        m = finished("Noisy Wood", tags=["wood"])
        tree = m.node_tree
        ao = tree.nodes.new("ShaderNodeAmbientOcclusion")
        ao.name = "Cavity AO"
        tree.links.new(ao.outputs["Color"], principled(m).inputs["Base Color"])
        noise = tree.nodes.new("ShaderNodeTexNoise")
        noise.name = "Grain Noise"
        ramp = tree.nodes.new("ShaderNodeMath")
        ramp.name = "Rough Math"
        ramp.operation = 'MULTIPLY'
        ramp.inputs[1].default_value = 0.5
        tree.links.new(noise.outputs["Fac"], ramp.inputs[0])
        tree.links.new(ramp.outputs[0], principled(m).inputs["Roughness"])
        return m

    def noise_material(self):
        m = finished("Noisy Wood", tags=["wood"])
        tree = m.node_tree
        noise = tree.nodes.new("ShaderNodeTexNoise")
        noise.name = "Grain Noise"
        tree.links.new(noise.outputs["Color"], principled(m).inputs["Base Color"])
        ramp = tree.nodes.new("ShaderNodeMath")
        ramp.name = "Rough Math"
        ramp.operation = 'MULTIPLY'
        ramp.inputs[1].default_value = 0.5
        tree.links.new(noise.outputs["Fac"], ramp.inputs[0])
        tree.links.new(ramp.outputs[0], principled(m).inputs["Roughness"])
        return m

    def test_unsupported_node_reported_with_material_and_node(self):
        reset()
        m = self.ao_material()
        ex = nodes.material_export(m)
        self.assertEqual(ex.kind, 'GRAPH')
        errs = ex.graph.unsupported()
        self.assertEqual([i.node for i in errs], ["Cavity AO"])   # the noise is supported
        self.assertTrue(all(i.bakeable for i in errs))
        probs = [p for p in validate.problems(bpy.context.scene) if p.code == 'UNSUPPORTED_NODE']
        self.assertEqual({p.id_name for p in probs}, {"Noisy Wood"})
        text = "\n".join(str(p) for p in probs)
        self.assertIn("material 'Noisy Wood'", text)
        self.assertIn("'Cavity AO'", text)
        db = os.path.join(self.tmp, "db")
        with self.assertRaises(export.ExportError) as cm:
            export.export_database(bpy.context.scene, db, check=False, log=lambda *a: None)
        self.assertIn("Cavity AO", cm.exception.details())
        self.assertIn("Noisy Wood", cm.exception.details())
        r = export.export_database(bpy.context.scene, db, check=False, allow_unsupported=True,
                                   log=lambda *a: None)
        self.assertEqual([w for w in r.warnings if "Cavity AO" in w and "dropped" in w],
                         [w for w in r.warnings if "Cavity AO" in w])
        self.assertEqual(len([w for w in r.warnings if "Cavity AO" in w]), 1)
        el = parse(os.path.join(db, "materials", "noisy_wood.xml"))
        self.assertIsNone(el.find("base_color"))
        self.assertEqual([(d.get("node"), d.get("type")) for d in el.findall("graph/dropped")],
                         [("Cavity AO", "AmbientOcclusion")])
        types = [n.get("type") for n in el.find("graph").findall("node")]
        self.assertEqual(sorted(types), ["BsdfPrincipled", "Math", "TexNoise"])
        # the dropped link: the Base Color keeps its own unlinked value
        bsdf = next(n for n in el.find("graph").findall("node")
                    if n.get("type") == "BsdfPrincipled")
        self.assertEqual(next(i.get("value") for i in bsdf.findall("input")
                              if i.get("name") == "Base Color"), "0.5 0.5 0.5 1")

    def test_node_paths_expressed(self):
        reset()
        m = finished("Tinted", tags=["wood"])
        tree = m.node_tree
        bsdf = principled(m)
        img = tree.nodes.new("ShaderNodeTexImage")
        img.image = bpy.data.images.load(ALBEDO)
        mix = tree.nodes.new("ShaderNodeMix")
        mix.data_type = 'RGBA'
        mix.blend_type = 'MULTIPLY'
        mix.inputs["Factor"].default_value = 1.0
        a = next(s for s in mix.inputs if s.name == "A" and s.type == 'RGBA')
        b = next(s for s in mix.inputs if s.name == "B" and s.type == 'RGBA')
        b.default_value = (0.5, 0.25, 1.0, 1.0)
        out = next(s for s in mix.outputs if s.type == 'RGBA')
        tree.links.new(img.outputs["Color"], a)
        tree.links.new(out, bsdf.inputs["Base Color"])
        rimg = tree.nodes.new("ShaderNodeTexImage")
        rimg.image = bpy.data.images.load(ALBEDO, check_existing=False)
        rimg.image.colorspace_settings.name = 'Non-Color'
        sep = tree.nodes.new("ShaderNodeSeparateColor")
        tree.links.new(rimg.outputs["Color"], sep.inputs[0])
        tree.links.new(sep.outputs["Red"], bsdf.inputs["Roughness"])
        mapping = tree.nodes.new("ShaderNodeMapping")
        mapping.vector_type = 'TEXTURE'
        mapping.inputs["Scale"].default_value = (4.0, 4.0, 1.0)
        tree.links.new(mapping.outputs[0], rimg.inputs["Vector"])
        val = tree.nodes.new("ShaderNodeValue")
        val.outputs[0].default_value = 0.25
        tree.links.new(val.outputs[0], bsdf.inputs["Metallic"])
        rgb = tree.nodes.new("ShaderNodeRGB")
        rgb.outputs[0].default_value = (0.1, 0.2, 0.3, 1.0)
        tree.links.new(rgb.outputs[0], bsdf.inputs["Emission"])
        bsdf.inputs["Emission Strength"].default_value = 3.0
        an = nodes.analyze(m)
        self.assertEqual(an.errors, [])
        bc = an.params["base_color"]
        self.assertEqual(tuple(round(x, 6) for x in bc.value), (0.5, 0.25, 1.0))
        self.assertEqual(bc.texture.colorspace, "srgb")
        r = an.params["roughness"].texture
        self.assertEqual((r.colorspace, r.scale), ("linear", (0.25, 0.25)))
        self.assertAlmostEqual(an.params["metallic"].value, 0.25)
        em = an.params["emission"]
        self.assertEqual((tuple(round(x, 6) for x in em.value), em.strength),
                         ((0.1, 0.2, 0.3), 3.0))
        # a Bump node on Normal and a Mapping of Object coordinates are not expressible
        bump = tree.nodes.new("ShaderNodeBump")
        tree.links.new(bump.outputs[0], bsdf.inputs["Normal"])
        tc = tree.nodes.new("ShaderNodeTexCoord")
        tree.links.new(tc.outputs["Object"], mapping.inputs["Vector"])
        an = nodes.analyze(m)
        self.assertEqual({(i.input, i.node_type) for i in an.unsupported()},
                         {("Normal", "Bump"), ("Roughness", "Texture Coordinate")})

    def test_bake_unsupported_inputs(self):
        reset()
        m = self.noise_material()
        bpy.context.scene.render.engine = 'BLENDER_EEVEE'
        baked = nodes.bake_inputs(m, resolution=16, samples=1)
        self.assertEqual(sorted(baked), ["base_color", "roughness"])
        self.assertEqual(bpy.context.scene.render.engine, 'BLENDER_EEVEE')  # restored
        self.assertNotIn("synthpipe_bake_plane", bpy.data.objects)
        an = nodes.analyze(m)
        self.assertEqual(an.errors, [])
        bc = an.params["base_color"].texture
        self.assertEqual(bc.colorspace, "srgb")
        self.assertIsNotNone(bc.image.packed_file)
        self.assertEqual(an.params["roughness"].texture.colorspace, "linear")
        px = list(an.params["roughness"].texture.image.pixels)
        self.assertGreater(max(px[0::4]) - min(px[0::4]), 0.01)  # the noise is in the image
        self.assertLess(max(px[0::4]), 0.6)                      # x 0.5 of the noise
        px = list(bc.image.pixels)
        self.assertGreater(max(px[0::4]) - min(px[0::4]), 0.01)
        db = os.path.join(self.tmp, "db")
        r = export.export_database(bpy.context.scene, db, cli=CLI, check=CLI is not None,
                                   log=lambda *a: None)
        mat = parse(os.path.join(db, "materials", "noisy_wood.xml"))
        self.assertTrue(os.path.isfile(os.path.join(db, mat.find("base_color/texture")
                                                     .get("file"))))
        if CLI is not None:
            self.assertEqual(r.check_status, 0, r.check_output)


class TestHeadless(TempDirTest):
    def run_blender(self, blend, *args):
        cmd = [bpy.app.binary_path, "-b", "--factory-startup", blend, "--python-exit-code", "1",
               "-P", CLI_SCRIPT, "--"] + list(args)
        return subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                              timeout=300)

    def test_cli_export(self):
        build_scene(self.tmp)
        blend = os.path.join(self.tmp, "scene.blend")
        bpy.ops.wm.save_as_mainfile(filepath=blend)
        db = os.path.join(self.tmp, "db")
        args = ["export", "--db", db] + (["--check", CLI] if CLI else ["--no-check"])
        r = self.run_blender(blend, *args)
        self.assertEqual(r.returncode, 0, r.stdout)
        self.assertIn("4 materials, 2 models, 1 environments, 2 classes", r.stdout)
        self.assertTrue(os.path.isfile(os.path.join(db, "meshes", "chair.spm")))
        r = self.run_blender(blend, "export")          # missing --db
        self.assertEqual(r.returncode, 2, r.stdout)
        self.assertIn("--db", r.stdout)
        r = self.run_blender(blend, "frobnicate")
        self.assertEqual(r.returncode, 2, r.stdout)
        # unsupported nodes: refused unless --allow-unsupported
        m = bpy.data.materials["Oak"]
        tree = m.node_tree
        wire = tree.nodes.new("ShaderNodeWireframe")
        tree.links.new(wire.outputs["Fac"], principled(m).inputs["Roughness"])
        bpy.ops.wm.save_as_mainfile(filepath=blend)
        r = self.run_blender(blend, "export", "--db", db, "--no-check")
        self.assertEqual(r.returncode, 2, r.stdout)
        self.assertIn("material 'Oak'", r.stdout)
        self.assertIn("Wireframe", r.stdout)
        r = self.run_blender(blend, "export", "--db", db, "--no-check", "--allow-unsupported")
        self.assertEqual(r.returncode, 0, r.stdout)
        self.assertEqual(r.stdout.count("warning: material 'Oak': node 'Wireframe'"), 1, r.stdout)
        r = self.run_blender(blend, "validate")
        self.assertEqual(r.returncode, 2, r.stdout)


if __name__ == "__main__":
    unittest.main()
