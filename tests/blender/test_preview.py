"""Tests of addon/sampling.py and addon/preview.py (the randomizer check).

Runs under tests/blender/run.py (which registers the add-on), or on its own:

    blender -b --factory-startup --python-exit-code 1 -P tests/blender/test_preview.py

(it then registers the add-on from the source tree itself; arguments after
``--`` select tests by name).  The comparisons with the C sampler run the
synthpipe command line: $SYNTHPIPE_CLI (run.py --synthpipe), else synthpipe
on PATH, else build/synthpipe of the repository; they are skipped when there
is none, and a failure notes when the program is older than native/src.

SamplingTest: addon/sampling.py bit for bit against scipy and the C library
(vectors of the three sequences, candidate lists, choices, slot="*"
rotation, weights and pools, the bundled default scenario).  PreviewTest:
the randomizer check (grid, legal materials only, determinism, pages, the
C sampler's choices for the documented scenario, Remove preview restoring
the file, also across save and reload).
"""

import os
import re
import shutil
import subprocess
import sys
import tempfile
import unittest
import xml.etree.ElementTree as ET

import bpy

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
ADDON_DIR = os.path.join(REPO, "addon")


# --- finding the add-on and the CLI ---------------------------------------------

def _addon_package():
    """The imported add-on package (the one whose files are addon/ of this repo)."""
    for name, mod in list(sys.modules.items()):
        f = getattr(mod, "__file__", None) or ""
        paths = list(getattr(mod, "__path__", []) or [])
        if name.endswith(".preview") or name == "preview":
            continue
        if any(os.path.realpath(p) == os.path.realpath(ADDON_DIR) for p in paths):
            return mod
        if f and os.path.realpath(os.path.dirname(f)) == os.path.realpath(ADDON_DIR) \
                and os.path.basename(f) == "__init__.py":
            return mod
    return None


_STANDALONE_TMP = None


def register_from_source():
    """Register the add-on from addon/ unless it already is (run.py does it)."""
    global _STANDALONE_TMP
    if hasattr(bpy.types.Scene, "synthpipe") and _addon_package() is not None:
        return
    pkg = _addon_package()
    if pkg is None:
        _STANDALONE_TMP = tempfile.mkdtemp(prefix="synthpipe-addon-")
        import atexit
        atexit.register(shutil.rmtree, _STANDALONE_TMP, True)
        os.symlink(ADDON_DIR, os.path.join(_STANDALONE_TMP, "synthpipe"))
        sys.path.insert(0, _STANDALONE_TMP)
        import importlib
        pkg = importlib.import_module("synthpipe")
    if hasattr(pkg, "register"):
        pkg.register()
        return
    # no addon/__init__.py yet: the properties and the preview by hand
    import importlib
    props = importlib.import_module(pkg.__name__ + ".properties")
    prev = importlib.import_module(pkg.__name__ + ".preview")
    for cls in props.classes + prev.classes:
        bpy.utils.register_class(cls)
    for idtype, attr, group in props.POINTERS:
        setattr(idtype, attr, bpy.props.PointerProperty(type=group))


def modules():
    import importlib
    pkg = _addon_package()
    if pkg is None:
        register_from_source()
        pkg = _addon_package()
    return (importlib.import_module(pkg.__name__ + ".sampling"),
            importlib.import_module(pkg.__name__ + ".preview"))


def find_cli():
    """$SYNTHPIPE_CLI, else synthpipe on PATH, else build/synthpipe (as run.py)."""
    env = os.environ.get("SYNTHPIPE_CLI")
    cands = [env] if env else []
    cands += [shutil.which("synthpipe"), os.path.join(REPO, "build", "synthpipe")]
    for c in cands:
        if c and os.path.isfile(c) and os.access(c, os.X_OK):
            return c
    return None


CLI = find_cli()


def _stale_note():
    """A hint when the CLI is older than the C sources it should be built from."""
    src = os.path.join(REPO, "native", "src")
    try:
        newest = max(os.path.getmtime(os.path.join(src, f)) for f in os.listdir(src))
        if CLI and os.path.getmtime(CLI) < newest:
            return " (note: %s is older than native/src: rebuild it?)" % CLI
    except OSError:
        pass
    return ""
needs_cli = unittest.skipUnless(CLI, "no synthpipe CLI (set SYNTHPIPE_CLI or build build/synthpipe)")


def work_dir(prefix):
    """A fresh folder for a test class: under $SYNTHPIPE_TEST_WORK (run.py --work,
    kept) or a temporary one (removed)."""
    root = os.environ.get("SYNTHPIPE_TEST_WORK")
    if root:
        os.makedirs(root, exist_ok=True)
    return tempfile.mkdtemp(prefix=prefix, dir=root or None)


def run_cli(*args):
    p = subprocess.run([CLI] + list(args), capture_output=True, text=True)
    if p.returncode != 0:
        raise AssertionError("synthpipe %s failed (%d):\n%s%s" % (
            " ".join(args), p.returncode, p.stdout, p.stderr))
    return p.stdout


def read_scenes(out):
    """{sample index: (vector [float], {object name: {slot: (material, candidate, u)}})}"""
    scenes = {}
    for fn in os.listdir(out):
        m = re.match(r"scene_(\d+)\.xml$", fn)
        if not m:
            continue
        root = ET.parse(os.path.join(out, fn)).getroot()
        vec = [float(x) for x in root.find("sample").text.split()]
        params = {p.get("name"): int(p.get("coord")) for p in root.find("parameters")}
        objs = {}
        for o in root.findall("object"):
            objs[o.get("name")] = {
                "model": o.get("model"),
                "slots": {s.get("name"): (s.get("material"), s.get("candidate"), s.get("u"),
                                          s.get("rule")) for s in o.findall("slot")},
            }
        scenes[int(m.group(1))] = (vec, params, objs)
    return scenes


# --- a small database written by hand (sampling tests) ---------------------------------

DB_MATERIALS = [
    # id, kind, tags, targets, pool
    ("birch", "universal", "wood", None, None),
    ("chrome", "universal", "metal", None, "train"),
    ("linen", "universal", "fabric", None, "test"),
    ("oak", "universal", "wood furniture", None, "train val"),
    ("pine", "universal", "wood", None, None),
    ("rubber", "both", "rubber", "tire", None),
    ("screen_a", "targeted", None, "tv_screen", None),
    ("screen_b", "targeted", None, "tv_screen", "val test"),
    ("steel", "fixed", None, None, None),
    ("tire_worn", "targeted", None, "tire", "train"),
    ("walnut", "universal", "wood", None, "train"),
    ("wool", "universal", "fabric", None, None),
    ("zinc", "universal", "metal", None, None),
]
DB_MODELS = [
    ("bench", "thing", [("seat", "tags", "wood fabric"), ("legs", "material", "steel"),
                        ("feet", "tags", "rubber metal")]),
    ("cart", "thing", [("wheel", "target", "tire"), ("seat", "tags", "wood"),
                       ("frame", "tags", "metal")]),
    ("tv", "thing", [("screen", "target", "tv_screen"), ("case", "tags", "metal")]),
]


def write_db(root, materials=DB_MATERIALS, models=DB_MODELS, classes=("thing",)):
    os.makedirs(os.path.join(root, "materials"))
    os.makedirs(os.path.join(root, "models"))
    with open(os.path.join(root, "database.xml"), "w") as f:
        f.write('<database format="1" name="test">\n')
        for i, c in enumerate(classes):
            f.write('  <class name="%s" id="%d"/>\n' % (c, i + 1))
        f.write("</database>\n")
    # file names deliberately unrelated to ids: the order must come from the ids
    for n, (mid, kind, tags, targets, pool) in enumerate(reversed(materials)):
        attrs = 'id="%s" kind="%s"' % (mid, kind)
        if tags:
            attrs += ' tags="%s"' % tags
        if targets:
            attrs += ' targets="%s"' % targets
        if pool:
            attrs += ' pool="%s"' % pool
        with open(os.path.join(root, "materials", "m%02d.xml" % n), "w") as f:
            f.write("<material %s/>\n" % attrs)
    for mid, cls, slots in models:
        with open(os.path.join(root, "models", mid + ".xml"), "w") as f:
            f.write('<model id="%s" class="%s">\n  <primitive shape="cube"/>\n' % (mid, cls))
            for name, kind, val in slots:
                f.write('  <slot name="%s" %s="%s"/>\n' % (name, kind, val))
            f.write("</model>\n")


def py_materials(sampling, materials=DB_MATERIALS):
    out = []
    for mid, kind, tags, targets, pool in materials:
        out.append(sampling.Material(
            mid, universal=kind in ("universal", "both"), targeted=kind in ("targeted", "both"),
            tags=(tags or "").split(), targets=(targets or "").split(),
            pools=sampling.pool_mask((pool or "").split())))
    return out


def py_slots(sampling, slots):
    out = []
    for name, kind, val in slots:
        if kind == "tags":
            out.append(sampling.Slot(name, "tags", tags=val.split()))
        elif kind == "target":
            out.append(sampling.Slot(name, "target", target=val))
        else:
            out.append(sampling.Slot(name, "fixed", material=val))
    return out


class SamplingTest(unittest.TestCase):
    """addon/sampling.py against scipy and the C library."""

    @classmethod
    def setUpClass(cls):
        cls.s, _ = modules()
        cls.tmp = work_dir("synthpipe-sampling-")

    @classmethod
    def tearDownClass(cls):
        if not os.environ.get("SYNTHPIPE_TEST_WORK"):
            shutil.rmtree(cls.tmp, ignore_errors=True)

    def test_hash_and_scramble_reference_values(self):
        s = self.s
        self.assertEqual(s.hash64(0), 0)
        # splitmix64's output function, by hand
        x = 1
        x = ((x ^ (x >> 30)) * 0xBF58476D1CE4E5B9) % 2 ** 64
        x = ((x ^ (x >> 27)) * 0x94D049BB133111EB) % 2 ** 64
        self.assertEqual(s.hash64(1), x ^ (x >> 31))
        self.assertEqual(s.reverse_bits32(1), 1 << 31)
        self.assertEqual(s.reverse_bits32(0xF0000000), 0xF)
        # the scramble is a bijection on a low-bit window (nested: the top
        # 8 bits of the output depend on the top 8 bits of the input only)
        seed = s.dimension_seed(7, 3)
        tops = {s.owen_scramble_u32(v << 24, seed) >> 24 for v in range(256)}
        self.assertEqual(len(tops), 256)
        for v in (0x12345678, 0x12FFFFFF):
            self.assertEqual(s.owen_scramble_u32(v, seed) >> 24,
                             s.owen_scramble_u32(0x12000000, seed) >> 24)
        # FNV-1a 64 reference values
        self.assertEqual(s.fnv1a64(""), 0xCBF29CE484222325)
        self.assertEqual(s.fnv1a64("a"), 0xAF63DC4C8601EC8C)

    def test_docs_table(self):
        pts = self.s.sobol_u32(0, 5, 4)
        want = [[0, 0, 0, 0], [0.5] * 4, [0.75, 0.25, 0.25, 0.25],
                [0.25, 0.75, 0.75, 0.75], [0.375, 0.375, 0.625, 0.875]]
        self.assertEqual([[u / 2 ** 32 for u in p] for p in pts], want)

    def test_embedded_table_equals_scipy(self):
        s = self.s
        if not s.have_scipy():
            self.skipTest("scipy is not available")
        from scipy.stats import qmc
        a = s.sobol_u32(0, 1024, 64, use_scipy=True)
        b = s.sobol_u32(0, 1024, 64, use_scipy=False)
        self.assertEqual(a, b)
        ref = qmc.Sobol(64, scramble=False).random(1024)  # bits=30: u = 4 k
        self.assertEqual(a, [[int(x * 2 ** 32) for x in row] for row in ref.tolist()])
        for start in (12345, (1 << 20) + 3):
            self.assertEqual(s.sobol_u32(start, 8, 64, use_scipy=True),
                             s.sobol_u32(start, 8, 64, use_scipy=False), start)
        # far out (scipy's fast_forward is slow: few dimensions); v_31 and v_32
        for start in ((1 << 30) - 3, (1 << 31) - 3):
            self.assertEqual(s.sobol_u32(start, 8, 2, use_scipy=True),
                             s.sobol_u32(start, 8, 2, use_scipy=False), start)

    def test_choices(self):
        s = self.s
        self.assertEqual(s.choose_index(0.0, 3), 0)
        self.assertEqual(s.choose_index(s.to_unit(2 ** 32 - 1), 3), 2)
        self.assertEqual(s.choose_index(0.5, 2), 1)
        self.assertEqual(s.choose_index(1.0, 4), 3)  # clamped
        self.assertEqual(s.choose_index(float("nan"), 4), 0)
        cdf = s.build_cdf([1, 0, 3, 0])
        self.assertEqual(cdf, [0.25, 0.25, 1.0, 1.0])
        self.assertEqual(s.choose_weighted(0.2, cdf), 0)
        self.assertEqual(s.choose_weighted(0.25, cdf), 2)
        self.assertIsNone(s.build_cdf([2, 2, 2]))
        self.assertEqual(s.rotate_u32(2 ** 32 - 1, 2), 1)

    def test_compatibility_rule(self):
        s = self.s
        mats = py_materials(s)
        ids = lambda slot, pools=s.POOL_ALL: [m.id for m in s.slot_candidates(mats, slot, pools)]
        self.assertEqual(ids(s.Slot("a", "tags", tags=["wood", "fabric"])),
                         ["birch", "linen", "oak", "pine", "walnut", "wool"])
        self.assertEqual(ids(s.Slot("a", "tags", tags=["wood", "fabric"]), 1),
                         ["birch", "oak", "pine", "walnut", "wool"])
        self.assertEqual(ids(s.Slot("a", "tags", tags=["rubber"])), ["rubber"])
        self.assertEqual(ids(s.Slot("a", "target", target="tire")), ["rubber", "tire_worn"])
        self.assertEqual(ids(s.Slot("a", "target", target="rubber")), [])  # a tag is no target
        self.assertEqual(ids(s.Slot("a", "target", target="tire"), 4), ["rubber"])
        self.assertEqual(ids(s.Slot("a", "target", target="tv_screen"), 1), ["screen_a"])
        self.assertEqual(ids(s.Slot("a", "fixed", material="steel"), 1), ["steel"])
        # "fixed" materials are never random candidates
        self.assertNotIn("steel", ids(s.Slot("a", "tags", tags=["metal"])))

    def _vectors(self, kind, seed, dims, samples, offset=None):
        path = os.path.join(self.tmp, "v.xml")
        params = "".join('<param name="user.p%d"><uniform min="0" max="1"/></param>' % d
                         for d in range(dims))
        split = '<split name="s" offset="%d"/>' % offset if offset is not None else ""
        with open(path, "w") as f:
            f.write('<scenario format="1" name="v"><sampling samples="%d" seed="%d" '
                    'sequence="%s"/>%s%s</scenario>' % (samples, seed, kind, params, split))
        out = run_cli("sample", path, "--db", os.path.join(REPO, "materials_db"),
                      "--print-vectors", "--quiet")
        rows = [l.split() for l in out.splitlines() if l.strip() and not l.startswith("#")]
        return {int(r[0]): [float(x) for x in r[1:]] for r in rows}

    @needs_cli
    def test_vectors_match_the_c_library(self):
        s = self.s
        for kind in s.SEQUENCE_KINDS:
            for seed in (0, 1, 2022, (1 << 40) + 3):
                got = self._vectors(kind, seed, 6, 300)
                pts = s.points_u32(kind, 0, 300, 6, seed)
                self.assertEqual(len(got), 300)
                for i in range(300):
                    self.assertEqual(got[i], [s.to_unit(u) for u in pts[i]], (kind, seed, i))
        # far into the sequence (a split offset): scipy's fast_forward
        got = self._vectors("sobol-owen", 9, 3, 16, offset=(1 << 30) - 5)
        pts = s.points_u32("sobol-owen", (1 << 30) - 5, 16, 3, 9)
        for i in range(16):
            self.assertEqual(got[i], [s.to_unit(u) for u in pts[i]], i)
        if s.have_scipy():  # the embedded table gives the same
            self.assertEqual(pts, s.owen_u32((1 << 30) - 5, 16, 3, 9, use_scipy=False))

    def _resolve_and_compare(self, scenario, objects, split_pools=None, weights=None):
        """Sample ``scenario`` with the test database and check every slot choice.
        objects: {object name: {slot name or '*': rule name}}."""
        s = self.s
        db = os.path.join(self.tmp, "db")
        if not os.path.isdir(db):
            write_db(db)
        path = os.path.join(self.tmp, "sc.xml")
        with open(path, "w") as f:
            f.write(scenario)
        out = os.path.join(self.tmp, "out-%d" % len(os.listdir(self.tmp)))
        run_cli("sample", path, "--db", db, "--out", out, "--quiet")
        scenes = read_scenes(out)
        self.assertTrue(scenes)
        mats = py_materials(s)
        models = {mid: py_slots(s, slots) for mid, _, slots in DB_MODELS}
        pools = split_pools or s.POOL_ALL
        checked = 0
        for idx, (vec, params, objs) in sorted(scenes.items()):
            for oname, rules in objects.items():
                o = objs[oname]
                for slot in models[o["model"]]:
                    mat, cand, u_txt, rule = o["slots"][slot.name]
                    if not slot.dummy:
                        self.assertEqual(mat, slot.material)
                        continue
                    star = slot.name not in rules
                    rname = rules["*" if star else slot.name]
                    self.assertEqual(rule, rname)
                    u = int(vec[params[rname]] * 2 ** 32)
                    cands = s.slot_candidates(mats, slot, pools)
                    cdf = None
                    if weights and rname in weights:
                        cdf = s.build_cdf([s.material_weight(weights[rname], m) for m in cands])
                    pos, m, u_used = s.choose_material(
                        cands, u, catch_all_name=slot.name if star else None, cdf=cdf)
                    self.assertEqual((m.id, str(pos)), (mat, cand),
                                     (idx, oname, slot.name, CLI + _stale_note()))
                    self.assertEqual(float(u_txt), s.to_unit(u_used), CLI + _stale_note())
                    checked += 1
        return checked

    @needs_cli
    def test_material_choice_matches_the_c_sampler(self):
        sc = """<scenario format="1" name="mat">
  <sampling samples="256" seed="77" sequence="sobol-owen"/>
  <object name="a">
    <model ids="bench cart tv"/>
    <material slot="*"/>
  </object>
  <object name="b">
    <model ids="bench cart"/>
    <material slot="seat"/>
    <material slot="*"/>
  </object>
</scenario>
"""
        n = self._resolve_and_compare(sc, {"a": {"*": "a.material.*"},
                                           "b": {"seat": "b.material.seat", "*": "b.material.*"}})
        self.assertGreater(n, 256 * 3)

    @needs_cli
    def test_material_choice_with_pools_and_weights(self):
        sc = """<scenario format="1" name="mat">
  <sampling samples="128" seed="5" sequence="random"/>
  <object name="a">
    <model ids="bench cart"/>
    <material slot="*">
      <weight tag="wood" value="3"/>
      <weight id="birch" value="0"/>
    </material>
  </object>
  <split name="train" pool="train"/>
</scenario>
"""
        w = {"a.material.*": [("tag", "wood", 3.0), ("id", "birch", 0.0)]}
        n = self._resolve_and_compare(sc.replace('<split name="train" pool="train"/>', ""),
                                      {"a": {"*": "a.material.*"}}, weights=w)
        self.assertGreater(n, 128)
        # the same with a pool: sample only the split, into OUT itself
        s = self.s
        db = os.path.join(self.tmp, "db")
        path = os.path.join(self.tmp, "sc2.xml")
        with open(path, "w") as f:
            f.write(sc)
        out = os.path.join(self.tmp, "out-train")
        run_cli("sample", path, "--db", db, "--out", out, "--split", "train", "--quiet")
        mats = py_materials(s)
        models = {mid: py_slots(s, slots) for mid, _, slots in DB_MODELS}
        for idx, (vec, params, objs) in read_scenes(out).items():
            o = objs["a"]
            for slot in models[o["model"]]:
                if not slot.dummy:
                    continue
                cands = s.slot_candidates(mats, slot, s.POOL_BITS["train"])
                cdf = s.build_cdf([s.material_weight(w["a.material.*"], m) for m in cands])
                u = int(vec[params["a.material.*"]] * 2 ** 32)
                pos, m, _ = s.choose_material(cands, u, slot.name, cdf)
                self.assertEqual(m.id, o["slots"][slot.name][0], (idx, slot.name))
                self.assertNotEqual(m.id, "birch")

    @needs_cli
    def test_bundled_default_scenario(self):
        """Every slot of the 64 samples of the one-object scenario (the bundled default
        before issue 11, tests/fixtures/scenarios/one-object.xml; the default's
        instances share one object name, which this comparison keys on)."""
        s = self.s
        dbdir = os.path.join(REPO, "materials_db")
        mats, models = [], {}
        for fn in sorted(os.listdir(os.path.join(dbdir, "materials"))):
            if not fn.endswith(".xml"):
                continue
            e = ET.parse(os.path.join(dbdir, "materials", fn)).getroot()
            kind = e.get("kind")
            mats.append(s.Material(e.get("id"), universal=kind in ("universal", "both"),
                                   targeted=kind in ("targeted", "both"),
                                   tags=(e.get("tags") or "").split(),
                                   targets=(e.get("targets") or "").split(),
                                   pools=s.pool_mask((e.get("pool") or "").split())))
        for fn in sorted(os.listdir(os.path.join(dbdir, "models"))):
            if not fn.endswith(".xml"):
                continue
            e = ET.parse(os.path.join(dbdir, "models", fn)).getroot()
            models[e.get("id")] = py_slots(s, [
                (x.get("name"), k, x.get(k)) for x in e.findall("slot")
                for k in ("tags", "target", "material") if x.get(k)])
        out = os.path.join(self.tmp, "out-default")
        run_cli("sample", os.path.join(REPO, "tests", "fixtures", "scenarios", "one-object.xml"),
                "--db", dbdir, "--out", out, "--quiet")
        scenes = read_scenes(out)
        self.assertEqual(len(scenes), 64)
        for idx, (vec, params, objs) in scenes.items():
            for oname, o in objs.items():
                for slot in models[o["model"]]:
                    mat, cand, u_txt, rule = o["slots"][slot.name]
                    if not slot.dummy:
                        self.assertEqual(mat, slot.material)
                        continue
                    star = rule.endswith(".*")
                    u = int(vec[params[rule]] * 2 ** 32)
                    pos, m, u_used = s.choose_material(
                        s.slot_candidates(mats, slot), u, slot.name if star else None)
                    self.assertEqual((m.id, str(pos)), (mat, cand),
                                     (idx, slot.name, CLI + _stale_note()))
                    self.assertEqual(float(u_txt), s.to_unit(u_used), CLI + _stale_note())


# --- the preview in Blender --------------------------------------------------------------

CUBE_V = [(-1, -1, -1), (1, -1, -1), (1, 1, -1), (-1, 1, -1),
          (-1, -1, 1), (1, -1, 1), (1, 1, 1), (-1, 1, 1)]
CUBE_F = [(0, 3, 2, 1), (4, 5, 6, 7), (0, 1, 5, 4), (1, 2, 6, 5), (2, 3, 7, 6), (3, 0, 4, 7)]


def clear_file():
    for attr in ("objects", "meshes", "materials", "curves", "collections", "cameras",
                 "lights", "fonts"):
        coll = getattr(bpy.data, attr)
        for idb in list(coll):
            if attr == "fonts":
                idb.user_clear()  # the builtin font keeps a user of its own
            coll.remove(idb)


def make_material(name, role="FINISHED", universal=False, targeted=False, tags=(),
                  targets=(), pool=(), dummy_kind="TAGS", dummy_tags=(), dummy_target=""):
    m = bpy.data.materials.new(name)
    p = m.synthpipe
    p.role = role
    p.universal = universal
    p.targeted = targeted
    for t in tags:
        p.tags.add().name = t
    for t in targets:
        p.targets.add().name = t
    p.pool = set(pool)
    p.dummy_kind = dummy_kind
    for t in dummy_tags:
        p.dummy_tags.add().name = t
    p.dummy_target = dummy_target
    m.diffuse_color = (0.2 + 0.05 * len(bpy.data.materials) % 0.8, 0.4, 0.6, 1.0)
    m.use_fake_user = role == "FINISHED"  # a material library: kept and exported
    return m


def make_object(name, mats, location=(0, 0, 0), export=True, cls="thing"):
    me = bpy.data.meshes.new(name)
    me.from_pydata(CUBE_V, [], CUBE_F)
    for i, f in enumerate(me.polygons):
        f.material_index = i % max(1, len(mats))
    for m in mats:
        me.materials.append(m)
    ob = bpy.data.objects.new(name, me)
    ob.location = location
    ob.synthpipe.export = export
    ob.synthpipe.semantic_class = cls
    bpy.context.scene.collection.objects.link(ob)
    return ob


def build_test_file():
    clear_file()
    M = make_material
    mats = {
        "oak": M("Oak", universal=True, tags=["wood", "furniture"]),
        "pine": M("Pine", universal=True, tags=["wood"], pool=["TRAIN"]),
        "walnut": M("Walnut", universal=True, tags=["wood"]),
        "linen": M("Linen", universal=True, tags=["fabric"], pool=["TEST"]),
        "rubber": M("Rubber", universal=True, targeted=True, tags=["rubber"], targets=["tire"]),
        "tire_worn": M("Tire worn", targeted=True, targets=["tire"]),
        "screen_off": M("Screen off", targeted=True, targets=["tv_screen"]),
        "screen_on": M("Screen on", targeted=True, targets=["tv_screen"]),
        "screen_test": M("Screen test", targeted=True, targets=["tv_screen"], pool=["VAL"]),
        "steel": M("Steel"),  # finished, neither universal nor targeted: fixed
        "chrome": M("Chrome", universal=True, tags=["metal"]),
        "d_seat": M("d_seat", role="DUMMY", dummy_tags=["wood", "fabric"]),
        "d_screen": M("d_screen", role="DUMMY", dummy_kind="TARGET", dummy_target="tv_screen"),
        "d_tire": M("d_tire", role="DUMMY", dummy_kind="TARGET", dummy_target="tire"),
        "d_trim": M("d_trim", role="DUMMY", dummy_tags=["rubber", "metal"]),
        "d_none": M("d_none", role="DUMMY", dummy_tags=["unobtainium"]),
    }
    objs = {
        "Chair": make_object("Chair", [mats["d_seat"], mats["steel"], mats["d_trim"]], (0, 0, 1)),
        "TV": make_object("TV", [mats["d_screen"], mats["steel"]], (0, 4, 1)),
        "Cart": make_object("Cart", [mats["d_tire"], mats["d_seat"], mats["d_trim"]], (0, 8, 1)),
        "Lamp": make_object("Lamp", [mats["d_trim"]], (0, -4, 1)),           # not selected
        "Bystander": make_object("Bystander", [mats["d_seat"]], (0, -8, 1), export=False),
    }
    objs["Chair"].rotation_euler = (0, 0, 0.3)
    objs["Cart"].scale = (1.5, 0.8, 0.5)
    sc = bpy.context.scene
    sc.synthpipe.preview_count = 9
    sc.synthpipe.preview_seed = 1234
    sc.synthpipe.preview_page = 0
    sc.synthpipe.preview_spacing = 0.0
    sc.synthpipe.classes.clear()
    c = sc.synthpipe.classes.add()
    c.name = "thing"
    c.class_id = 1
    return mats, objs


def select(names):
    vl = bpy.context.view_layer
    for o in bpy.context.scene.objects:
        o.select_set(o.name in names)
    vl.objects.active = bpy.data.objects[names[0]] if names else None


def _idprops(idb):
    return sorted(k for k in idb.keys())


def _group(p):
    """A PropertyGroup as plain data."""
    out = {}
    for prop in p.bl_rna.properties:
        k = prop.identifier
        if k == "rna_type":
            continue
        v = getattr(p, k)
        if prop.type == 'COLLECTION':
            v = [_group(i) for i in v]
        elif prop.type == 'POINTER':
            v = _group(v) if v is not None else None
        elif isinstance(v, set):
            v = sorted(v)
        elif hasattr(v, "__len__") and not isinstance(v, str):
            v = tuple(v)
        out[k] = v
    return out


def fingerprint(skip_page=False):
    bpy.context.view_layer.update()
    fp = {}
    for attr in dir(bpy.data):
        coll = getattr(bpy.data, attr, None)
        if not isinstance(coll, bpy.types.bpy_prop_collection) or attr in (
                "window_managers", "screens", "workspaces", "brushes", "palettes"):
            continue
        fp["names:" + attr] = sorted(i.name for i in coll)
    for o in bpy.data.objects:
        fp["object:" + o.name] = (
            o.type, o.data.name if o.data else None, o.parent.name if o.parent else None,
            tuple(round(x, 6) for row in o.matrix_world for x in row),
            [(s.link, s.material.name if s.material else None) for s in o.material_slots],
            _group(o.synthpipe), _idprops(o), sorted(c.name for c in o.users_collection),
            o.users)
    for m in bpy.data.meshes:
        fp["mesh:" + m.name] = ([x.name if x else None for x in m.materials], m.users,
                                len(m.vertices), len(m.polygons))
    for m in bpy.data.materials:
        fp["material:" + m.name] = (_group(m.synthpipe), m.users, _idprops(m))
    for c in bpy.data.collections:
        fp["collection:" + c.name] = (sorted(o.name for o in c.objects),
                                      sorted(x.name for x in c.children), _idprops(c))
    for s in bpy.data.scenes:
        g = _group(s.synthpipe)
        if skip_page:
            g.pop("preview_page", None)
        fp["scene:" + s.name] = (sorted(o.name for o in s.collection.objects),
                                 sorted(c.name for c in s.collection.children), g)
    return fp


def fits(mat, dummy):
    """The compatibility rule, straight from the Blender properties."""
    p, d = mat.synthpipe, dummy.synthpipe
    if p.role != "FINISHED":
        return False
    if d.dummy_kind == "TARGET":
        return p.targeted and d.dummy_target in [t.name for t in p.targets]
    return p.universal and bool({t.name for t in p.tags} & {t.name for t in d.dummy_tags})


class PreviewTest(unittest.TestCase):
    SOURCES = ["Chair", "TV", "Cart", "Bystander"]  # Bystander: not exported

    @classmethod
    def setUpClass(cls):
        cls.s, cls.p = modules()
        cls.tmp = work_dir("synthpipe-preview-")

    @classmethod
    def tearDownClass(cls):
        if not os.environ.get("SYNTHPIPE_TEST_WORK"):
            shutil.rmtree(cls.tmp, ignore_errors=True)

    def setUp(self):
        self.mats, self.objs = build_test_file()
        select(self.SOURCES)

    def preview(self):
        r = bpy.ops.synthpipe.preview_variants()
        self.assertEqual(r, {'FINISHED'})
        return self.copies()

    def copies(self):
        """{(source name, sample index): copy}"""
        out = {}
        for o in bpy.data.objects:
            if o.get(self.p.TAG) and o.type == 'MESH':
                out[(o[self.p.KEY_SOURCE], o[self.p.KEY_INDEX])] = o
        return out

    def assignment(self):
        return {k: [s.material.name if s.material else None for s in o.material_slots]
                for k, o in self.copies().items()}

    def test_grid_contents(self):
        copies = self.preview()
        n = bpy.context.scene.synthpipe.preview_count
        self.assertEqual(sorted(copies), sorted((src, i) for src in ("Chair", "TV", "Cart")
                                                for i in range(n)))
        coll = [c for c in bpy.data.collections if c.get(self.p.TAG)]
        self.assertEqual(len(coll), 1)
        self.assertEqual(coll[0].name, "synthpipe preview")
        self.assertIn(coll[0], list(bpy.context.scene.collection.children))
        for (src, i), o in copies.items():
            orig = bpy.data.objects[src]
            self.assertIs(o.data, orig.data)              # linked duplicate
            self.assertFalse(o.synthpipe.export)          # never exported
            self.assertEqual(list(o.users_collection), [coll[0]])
            # beside the originals, not on top of them
            self.assertGreater(o.matrix_world.translation.x, orig.matrix_world.translation.x + 1)
            for a, b in zip(o.matrix_world.to_3x3(), orig.matrix_world.to_3x3()):
                self.assertAlmostEqual((a - b).length, 0.0, places=6)
        # the originals are untouched
        for src in ("Chair", "TV", "Cart"):
            self.assertTrue(all(s.link == 'DATA' for s in bpy.data.objects[src].material_slots))
        self.assertEqual([m.name for m in bpy.data.objects["Chair"].data.materials],
                         ["d_seat", "Steel", "d_trim"])
        # one label per copy plus the header, naming the index and the materials
        labels = [o for o in coll[0].objects if o.type == 'FONT']
        self.assertEqual(len(labels), len(copies) + 1)
        for (src, i), o in copies.items():
            lab = [l for l in labels if l.name == "%s #%d label" % (src, i)]
            self.assertEqual(len(lab), 1)
            body = lab[0].data.body
            self.assertTrue(body.startswith("%s #%d\n" % (src, i)), body)
            for s in o.material_slots:
                if s.link == 'OBJECT':
                    self.assertIn(s.material.name, body)

    def test_only_legal_materials(self):
        copies = self.preview()
        finished = {m.name for m in bpy.data.materials if m.synthpipe.role == "FINISHED"}
        changed = 0
        for (src, i), o in copies.items():
            orig = bpy.data.objects[src]
            for si, (cs, os_) in enumerate(zip(o.material_slots, orig.material_slots)):
                dummy = os_.material
                if dummy.synthpipe.role == "FINISHED":   # fixed slot: kept
                    self.assertEqual(cs.material, dummy)
                    self.assertEqual(cs.link, 'DATA')
                    continue
                self.assertEqual(cs.link, 'OBJECT')
                self.assertIn(cs.material.name, finished)
                self.assertTrue(fits(cs.material, dummy), (src, i, si, cs.material.name))
                self.assertNotEqual(cs.material.name, "Steel")
                changed += 1
        self.assertEqual(changed, 9 * (2 + 1 + 3))
        # a variety of materials appears (9 variants, 5 wood/fabric candidates)
        seats = {copies[("Chair", i)].material_slots[0].material.name for i in range(9)}
        self.assertGreaterEqual(len(seats), 3)
        self.assertLessEqual(seats, {"Oak", "Pine", "Walnut", "Linen"})

    def test_slot_without_candidate_is_kept_and_reported(self):
        make_object("Broken", [self.mats["d_none"]], (0, -12, 1))
        select(["Broken", "Chair"])
        copies = self.preview()
        for i in range(9):
            b = copies[("Broken", i)]
            self.assertEqual(b.material_slots[0].material.name, "d_none")
            self.assertEqual(b.material_slots[0].link, 'DATA')
        res = self.p.build_preview(bpy.context, [bpy.data.objects["Broken"]], 0)
        self.assertEqual(res["missing"], [("Broken", "d_none")])

    def test_deterministic_and_seeded(self):
        a = (self.preview(), self.assignment())[1]
        self.p.remove_preview()
        b = (self.preview(), self.assignment())[1]
        self.assertEqual(a, b)
        bpy.context.scene.synthpipe.preview_seed = 99
        c = (self.preview(), self.assignment())[1]
        self.assertNotEqual(a, c)

    def test_pages(self):
        self.preview()
        first = self.assignment()
        select([])  # Next page keeps the previewed objects
        self.assertEqual(bpy.ops.synthpipe.preview_next(), {'FINISHED'})
        self.assertEqual(bpy.context.scene.synthpipe.preview_page, 1)
        keys = sorted(self.copies())
        self.assertEqual(keys, sorted((s, i) for s in ("Chair", "TV", "Cart")
                                      for i in range(9, 18)))
        self.assertEqual(bpy.ops.synthpipe.preview_previous(), {'FINISHED'})
        self.assertEqual(bpy.context.scene.synthpipe.preview_page, 0)
        self.assertEqual(self.assignment(), first)
        # page p with N per page is the same as one page of the indices p*N..p*N+N-1
        bpy.context.scene.synthpipe.preview_count = 3
        bpy.context.scene.synthpipe.preview_page = 2
        self.preview()
        small = self.assignment()
        self.assertEqual(sorted(small), sorted((s, i) for s in ("Chair", "TV", "Cart")
                                               for i in (6, 7, 8)))
        for k, v in small.items():
            self.assertEqual(v, first[k])

    def test_remove_restores_the_file(self):
        before = fingerprint()
        self.preview()
        self.assertNotEqual(fingerprint(), before)
        self.assertEqual(bpy.ops.synthpipe.preview_remove(), {'FINISHED'})
        self.assertEqual(fingerprint(), before)
        # after paging, and with a second preview replacing the first
        self.preview()
        bpy.ops.synthpipe.preview_next()
        bpy.ops.synthpipe.preview_next()
        self.preview()
        bpy.ops.synthpipe.preview_remove()
        self.assertEqual(fingerprint(skip_page=True), fingerprint_without_page(before))
        self.assertFalse(bpy.ops.synthpipe.preview_remove.poll())

    def test_remove_after_save_and_reload(self):
        base = os.path.join(self.tmp, "base.blend")
        prev = os.path.join(self.tmp, "with-preview.blend")
        done = os.path.join(self.tmp, "removed.blend")
        bpy.ops.wm.save_as_mainfile(filepath=base)
        bpy.ops.wm.open_mainfile(filepath=base)
        before = fingerprint()
        select(self.SOURCES)
        self.preview()
        bpy.ops.wm.save_as_mainfile(filepath=prev)
        bpy.ops.wm.open_mainfile(filepath=prev)
        self.assertEqual(len(self.copies()), 27)
        self.assertEqual(bpy.ops.synthpipe.preview_remove(), {'FINISHED'})
        self.assertEqual(fingerprint(), before)
        bpy.ops.wm.save_as_mainfile(filepath=done)
        bpy.ops.wm.open_mainfile(filepath=done)
        self.assertEqual(fingerprint(), before)

    @needs_cli
    def test_matches_the_c_sampler(self):
        """Export the file as a database, write the documented scenario, sample it
        and compare every material of every variant of two pages."""
        s, p = self.s, self.p
        sc = bpy.context.scene.synthpipe
        sc.preview_seed = 4242
        sc.preview_count = 7
        sc.preview_page = 1
        copies = self.preview()
        objs = p.preview_sources(bpy.context)
        self.assertEqual([o.name for o in objs], ["Cart", "Chair", "TV"])  # id order
        db = os.path.join(self.tmp, "db-match")
        shutil.rmtree(db, ignore_errors=True)
        export_database(db)
        # the documented coordinates: sorted dummy slot names, 0, 1, ...
        names = sorted({n for o in objs for n, ms in zip(p.slot_names(o), o.material_slots)
                        if ms.material and ms.material.synthpipe.role == "DUMMY"})
        self.assertEqual(names, ["d_screen", "d_seat", "d_tire", "d_trim"])
        samples = (sc.preview_page + 1) * sc.preview_count
        rules = "".join('    <material slot="%s"/>\n' % n for n in names)
        scenario = ('<scenario format="1" name="preview">\n'
                    '  <sampling samples="%d" seed="%d" sequence="sobol-owen" restart="object.model"/>\n'
                    '  <object name="object">\n    <model ids="cart chair tv" coord="%d"/>\n%s'
                    '  </object>\n</scenario>\n' % (samples, sc.preview_seed, len(names), rules))
        self.assertEqual(scenario.replace("\n", ""),
                         p.matching_scenario(objs, 4242, 1, 7).replace("\n", "")
                         .replace('<?xml version="1.0" encoding="UTF-8"?>', ""))
        path = os.path.join(self.tmp, "preview.xml")
        with open(path, "w") as f:
            f.write(scenario)
        out = os.path.join(self.tmp, "out-match")
        shutil.rmtree(out, ignore_errors=True)
        run_cli("sample", path, "--db", db, "--out", out, "--quiet")
        scenes = read_scenes(out)
        self.assertEqual(len(scenes), 3 * samples)
        by_id = {p.material_id(m): m.name for m in bpy.data.materials}
        checked = 0
        for j, o in enumerate(objs):
            for i in range(7, 14):
                vec, params, sobjs = scenes[j * samples + i]
                so = sobjs["object"]
                self.assertEqual(so["model"], p.model_id(o))
                cp = copies[(o.name, i)]
                for ms, cs, name in zip(o.material_slots, cp.material_slots, p.slot_names(o)):
                    mat = so["slots"][name][0]
                    self.assertEqual(by_id[mat], cs.material.name, (o.name, i, name))
                    checked += 1
        self.assertEqual(checked, 7 * (3 + 2 + 3))
        # and the preview's coordinates are the scene's sample vectors
        names2, rows = p.plan_for(objs, 4242, 1, 7)
        self.assertEqual(names2, names)
        for row in rows:
            vec = scenes[row["index"]][0]
            self.assertEqual([s.to_unit(u) for u in row["u"]], vec[:len(names)])


def _random_material(name, tags, in_group=False):
    """A finished universal material whose Emission colour is Object Info Random (directly,
    or through a node group)."""
    m = make_material(name, universal=True, tags=tags)
    m.use_nodes = True
    nt = m.node_tree
    nt.nodes.clear()
    out = nt.nodes.new("ShaderNodeOutputMaterial")
    em = nt.nodes.new("ShaderNodeEmission")
    nt.links.new(em.outputs["Emission"], out.inputs["Surface"])
    if in_group:
        g = bpy.data.node_groups.new(name + " group", "ShaderNodeTree")
        gi = g.nodes.new("NodeGroupInput")
        go = g.nodes.new("NodeGroupOutput")
        del gi
        g.outputs.new("NodeSocketFloat", "Value")
        oi = g.nodes.new("ShaderNodeObjectInfo")
        g.links.new(oi.outputs["Random"], go.inputs["Value"])
        gn = nt.nodes.new("ShaderNodeGroup")
        gn.node_tree = g
        nt.links.new(gn.outputs["Value"], em.inputs["Strength"])
    else:
        oi = nt.nodes.new("ShaderNodeObjectInfo")
        nt.links.new(oi.outputs["Random"], em.inputs["Strength"])
    return m


class RandomRuleTest(unittest.TestCase):
    """The randomizer check's Object Info Random setting (scene.synthpipe.preview_random):
    the <random> rule of its scenarios, checked with the C sampler, and its panels."""

    @classmethod
    def setUpClass(cls):
        cls.s, cls.p = modules()
        import importlib
        cls.np = importlib.import_module(_addon_package().__name__ + ".native_preview")
        cls.ui = importlib.import_module(_addon_package().__name__ + ".ui")
        cls.tmp = work_dir("synthpipe-random-")

    @classmethod
    def tearDownClass(cls):
        if not os.environ.get("SYNTHPIPE_TEST_WORK"):
            shutil.rmtree(cls.tmp, ignore_errors=True)

    def setUp(self):
        self.mats, self.objs = build_test_file()
        self.glow = _random_material("Glow", ["wood"])
        self.glow_group = _random_material("Glow group", ["fabric"], in_group=True)
        select(["Chair", "TV"])

    def test_reads_object_random(self):
        p = self.p
        self.assertTrue(p.reads_object_random(self.glow))
        self.assertTrue(p.reads_object_random(self.glow_group))
        self.assertFalse(p.reads_object_random(self.mats["oak"]))
        # an unlinked Random output does not count
        oi = next(n for n in self.glow.node_tree.nodes if n.bl_idname == "ShaderNodeObjectInfo")
        for link in list(oi.outputs["Random"].links):
            self.glow.node_tree.links.remove(link)
        self.assertFalse(p.reads_object_random(self.glow))
        # the Chair's seat takes wood or fabric: both Glow materials are candidates; the TV not
        self.assertEqual(p.random_readers([self.objs["Chair"]]), ["Glow group"])
        self.assertEqual(p.random_readers([self.objs["TV"]]), [])

    def test_rule_xml(self):
        s = self.s
        self.assertEqual(s.random_rule_xml("HASH"), "")
        self.assertEqual(s.random_rule_xml("UNIFORM", coord=3),
                         '    <random coord="3"><uniform min="0" max="1"/></random>\n')
        self.assertEqual(s.random_rule_xml("FIXED", 0.25),
                         '    <random><fixed value="0.25"/></random>\n')
        with self.assertRaises(ValueError):
            s.random_rule_xml("FIXED", 1.0)

    def _draw(self, panel, **ctx):
        sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
        import test_addon_core
        log = []
        fake = type("P", (), {})()
        fake.layout = test_addon_core.FakeLayout(self, log)
        base = dict(scene=bpy.context.scene, selected_objects=bpy.context.selected_objects)
        base.update(ctx)
        context = type("C", (), base)()
        panel.draw(fake, context)
        return log

    def test_panels(self):
        sc = bpy.context.scene.synthpipe
        sc.preview_random = 'HASH'
        log = self._draw(self.p.SYNTHPIPE_PT_preview)
        self.assertIn(("prop", "preview_random"), log)
        self.assertNotIn(("prop", "preview_random_value"), log)
        sc.preview_random = 'FIXED'
        log = self._draw(self.p.SYNTHPIPE_PT_preview)
        self.assertIn(("prop", "preview_random_value"), log)
        # the material panel shows the setting for a material that reads it, not otherwise
        log = self._draw(self.ui.SYNTHPIPE_PT_material, material=self.glow)
        self.assertIn(("prop", "preview_random"), log)
        log = self._draw(self.ui.SYNTHPIPE_PT_material, material=self.mats["oak"])
        self.assertNotIn(("prop", "preview_random"), log)

    def _sample(self, xml, db, tag):
        path = os.path.join(self.tmp, "scenario-%s.xml" % tag)
        with open(path, "w") as f:
            f.write(xml)
        out = os.path.join(self.tmp, "out-%s" % tag)
        shutil.rmtree(out, ignore_errors=True)
        run_cli("sample", path, "--db", db, "--out", out, "--quiet")
        got = {}
        for fn in sorted(os.listdir(out)):
            m = re.match(r"scene_(\d+)\.xml$", fn)
            if not m:
                continue
            root = ET.parse(os.path.join(out, fn)).getroot()
            vec = [float(x) for x in root.find("sample").text.split()]
            params = {q.get("name"): q for q in root.find("parameters")}
            o = root.find("object")
            slots = tuple((x.get("name"), x.get("material")) for x in o.findall("slot"))
            got[int(m.group(1))] = (vec, params, float(o.get("random")), o.get("model"), slots)
        return got

    @needs_cli
    def test_scenarios_with_the_c_sampler(self):
        """Per sample (no rule), Coordinate and Fixed: synthpipe sample gives every object the
        hash, its coordinate or the value, and the same materials in all three."""
        objs = self.p.preview_sources(bpy.context)
        db = os.path.join(self.tmp, "db")
        shutil.rmtree(db, ignore_errors=True)
        export_database(db)
        names, _ = self.p.plan_for(objs, 77, 0, 6)
        runs = {}
        for mode, value in (("HASH", 0.5), ("UNIFORM", 0.5), ("FIXED", 0.375)):
            xml = self.p.matching_scenario(objs, 77, 0, 6, (mode, value))
            self.assertEqual("<random" in xml, mode != "HASH")
            runs[mode] = self._sample(xml, db, mode.lower())
        self.assertEqual(len(runs["HASH"]), 2 * 6)
        coord = len(names) + 1
        for i, (vec, params, rnd, model, slots) in runs["HASH"].items():
            self.assertNotIn("object.random", params)
            for mode in ("UNIFORM", "FIXED"):
                self.assertEqual(runs[mode][i][3:], (model, slots), (mode, i))
                self.assertEqual(runs[mode][i][0][:coord], vec[:coord], (mode, i))
            u = runs["UNIFORM"][i]
            self.assertEqual(int(u[1]["object.random"].get("coord")), coord)
            self.assertAlmostEqual(u[2], u[0][coord], places=6)
            self.assertEqual(runs["FIXED"][i][2], 0.375)
        # the hash of the sequence point (restarted per model) and the object: one value per
        # point, the same for both models at a point
        hashes = {i: r[2] for i, r in runs["HASH"].items()}
        self.assertEqual(len(set(hashes.values())), 6)
        for i in range(6):
            self.assertEqual(hashes[i], hashes[i + 6])
        # the Render preview's per-model scenario carries the rule after the model's coordinate
        obj = objs[0]
        own = sorted({sl.name for sl in self.p.object_slots(obj) if sl is not None and sl.dummy},
                     key=self.s.id_key)
        xml = self.np.model_scenario_xml(self.p.model_id(obj), [(n, names.index(n)) for n in own],
                                         len(names), 77, 6, "one",
                                         self.np.staging_xml((0, 0, 1), 1.0),
                                         random=("FIXED", 0.625))
        self.assertIn('<random coord="%d"><fixed value="0.625"/></random>' % (len(names) + 1),
                      xml)
        one = self._sample(xml, db, "model")
        self.assertEqual(sorted(r[2] for r in one.values()), [0.625] * 6)
        for i, r in one.items():
            self.assertEqual(r[4], runs["HASH"][i][4], i)  # the grid's materials


def fingerprint_without_page(fp):
    fp = dict(fp)
    for k, v in list(fp.items()):
        if k.startswith("scene:"):
            g = dict(v[2])
            g.pop("preview_page", None)
            fp[k] = (v[0], v[1], g)
    return fp


def export_database(root):
    """The blend file as a database, by the add-on's exporter (addon/export.py)."""
    import importlib
    export = importlib.import_module(_addon_package().__name__ + ".export")
    try:
        export.export_database(bpy.context.scene, root, cli=CLI, check=bool(CLI), log=lambda *a: None)
    except export.ExportError as e:
        raise AssertionError("export failed: %s\n%s" % (
            e, "\n".join(str(x) for x in getattr(e, "problems", ()))))


def main():
    register_from_source()
    argv = [a for a in sys.argv[sys.argv.index("--") + 1:]] if "--" in sys.argv else []
    suite = unittest.defaultTestLoader.loadTestsFromModule(sys.modules[__name__])
    if argv:
        suite = unittest.TestSuite(t for t in _flatten(suite)
                                   if any(a in t.id() for a in argv))
    res = unittest.TextTestRunner(verbosity=2).run(suite)
    if not res.wasSuccessful():
        raise SystemExit(1)


def _flatten(suite):
    for t in suite:
        if isinstance(t, unittest.TestSuite):
            yield from _flatten(t)
        else:
            yield t


if __name__ == "__main__":
    main()
