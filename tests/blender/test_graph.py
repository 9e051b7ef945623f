# SPDX-License-Identifier: GPL-3.0-or-later
"""Tests of the shader-graph export (addon/graph.py, docs/format-graph.md; issue 10).

Run by tests/blender/run.py inside Blender 3.4 (ctest blender_addon).  The library of node
materials is scripts/gen_graph_materials.py's.
"""

import importlib.util
import os
import re
import shutil
import subprocess
import tempfile
import unittest
import xml.etree.ElementTree as ET

import bpy

from synthpipe import dbview, export, export_items, graph, graph_nodes, nodes, validate
from support import ROOT, work_dir

RNG = os.path.join(ROOT, "docs", "schemas", "database.rng")
CORE_TABLE = os.path.join(ROOT, "native", "src", "dataset", "graph_nodes_table.inc")
CLI_SCRIPT = os.path.join(ROOT, "addon", "cli.py")


def load_library():
    spec = importlib.util.spec_from_file_location(
        "gen_graph_materials", os.path.join(ROOT, "scripts", "gen_graph_materials.py"))
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


LIB = load_library()


class TempDirTest(unittest.TestCase):
    def setUp(self):
        self.tmp, self._rm = work_dir(self.id().split(".")[-1])
        bpy.ops.wm.read_homefile(use_empty=True)

    def tearDown(self):
        if self._rm:
            shutil.rmtree(self.tmp, ignore_errors=True)

    def export(self, db, **kw):
        kw.setdefault("check", False)
        return export.export_database(bpy.context.scene, db, scope={'MATERIALS'},
                                      log=lambda *a: None, **kw)


def check_graph_file(test, path):
    """Structural checks of one material file against the node table: ids, types, props and
    their values, inputs, links (existing sockets, topological order), output, exposes."""
    el = ET.parse(path).getroot()
    g = el.find("graph")
    if g is None:
        return el, None
    test.assertEqual(g.get("format"), "1")
    ids = {}
    for i, n in enumerate(g.findall("node")):
        test.assertEqual(n.get("id"), "n%d" % i, path)
        spec = graph_nodes.NODES.get(n.get("type"))
        test.assertIsNotNone(spec, "%s: node type %s" % (path, n.get("type")))
        ids[n.get("id")] = (i, spec, n)
        for p in n.findall("prop"):
            test.assertIn(p.get("name"), spec["props"], path)
            kind, items, _ = spec["props"][p.get("name")]
            if kind == "enum":
                test.assertIn(p.get("value"), items, path)
            elif kind in ("bool",):
                test.assertIn(p.get("value"), ("0", "1"), path)
        test.assertEqual(sorted(p.get("name") for p in n.findall("prop")), sorted(spec["props"]),
                         "%s: every prop of %s is written" % (path, n.get("type")))
        ins = {s[0]: s[2] for s in spec["inputs"]}
        for inp in n.findall("input"):
            test.assertIn(inp.get("name"), ins, path)
            width = {"FLOAT": 1, "VECTOR": 3, "COLOR": 4}[ins[inp.get("name")]]
            test.assertEqual(len(inp.get("value").split()), width, (path, inp.attrib))
        for o in n.findall("output"):
            test.assertIn(o.get("name"), [s[0] for s in spec["outputs"]], path)
        if spec["child"] == "image":
            im = n.find("image")
            test.assertIsNotNone(im, path)
            test.assertIn(im.get("colorspace"), ("srgb", "linear", "non-color"))
            test.assertTrue(os.path.isfile(os.path.join(os.path.dirname(os.path.dirname(path)),
                                                        im.get("file"))), im.get("file"))
        if spec["child"] == "ramp":
            test.assertGreaterEqual(len(n.find("ramp").findall("stop")), 1)
        if spec["child"] == "curve":
            c = n.find("curve")
            test.assertEqual(len(c.get("values").split()), 256 * 3)
            test.assertLess(float(c.get("min_x")), float(c.get("max_x")))

    def sock(ref, side):
        node, _, s = ref.partition(".")
        test.assertIn(node, ids, (path, ref))
        i, spec, _ = ids[node]
        names = [x[0] for x in spec["inputs" if side == "in" else "outputs"]]
        test.assertIn(s, names, (path, ref))
        types = {x[0]: x[2] for x in spec["inputs" if side == "in" else "outputs"]}
        return i, types[s]

    linked = set()
    for ln in g.findall("link"):
        fi, ft = sock(ln.get("from"), "out")
        ti, tt = sock(ln.get("to"), "in")
        test.assertLess(fi, ti, "%s: %s is before its user" % (path, ln.attrib))
        test.assertEqual(ft == "SHADER", tt == "SHADER", (path, ln.attrib))
        test.assertNotIn(ln.get("to"), linked, "%s: one link per input" % path)
        linked.add(ln.get("to"))
    for n in g.findall("node"):
        for inp in n.findall("input"):
            test.assertNotIn("%s.%s" % (n.get("id"), inp.get("name")), linked,
                             "%s: a linked input has no value" % path)
    out = g.find("output")
    _, st = sock(out.get("surface"), "out")
    test.assertEqual(st, "SHADER")
    names = set()
    for e in g.findall("expose"):
        test.assertNotIn(e.get("name"), names)
        names.add(e.get("name"))
        test.assertIn(e.get("node"), ids)
        test.assertIn(e.get("type"), ("float", "color"))
    test.assertLessEqual(len([e for e in g.findall("expose") if e.get("palette") == "1"]), 1)
    test.assertEqual(el.findall("expose") + el.findall("dropped"), [])   # inside <graph>
    return el, g


def xmllint_graph_ok():
    """True when docs/schemas/database.rng knows <graph> (graph-core's schema merged)."""
    try:
        with open(RNG) as f:
            return '"graph"' in f.read() and shutil.which("xmllint") is not None
    except OSError:
        return False


class TestTable(unittest.TestCase):
    def test_table_is_blender_34(self):
        """The committed table is what Blender 3.4 says of every node type (identifiers,
        types, defaults, props): scripts/gen_graph_nodes.py would write it again."""
        if bpy.app.version[:2] != (3, 4):
            self.skipTest("addon/graph_nodes.py is Blender 3.4's; this is %s"
                          % bpy.app.version_string)
        spec = importlib.util.spec_from_file_location(
            "gen_graph_nodes", os.path.join(ROOT, "scripts", "gen_graph_nodes.py"))
        gen = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(gen)
        self.assertEqual(gen.python_table(), graph_nodes.NODES)

    def test_table_agrees_with_core_registry(self):
        """Cross-check with the C core's registry native/src/dataset/graph_nodes_table.inc
        (written by scripts/gen_graph_nodes.py from the same scan): same node types, the same
        socket identifiers and types in the same order, the same props and enum items."""
        if not os.path.isfile(CORE_TABLE):
            self.skipTest("the core's node registry (graph-core) is not merged yet")
        text = open(CORE_TABLE).read()
        core = {}
        for m in re.finditer(r'^\s*\{"(\w+)", "[^"]*", (\w+|NULL), (\d+), (\w+|NULL), (\d+), '
                             r'(\w+|NULL), (\d+),', text, re.M):
            name, ins, nin, outs, nout, props, nprops = m.groups()

            def rows(sym):
                if sym == "NULL":
                    return []
                body = re.search(r"\b%s\[\] = \{(.*?)\n\};" % re.escape(sym), text, re.S).group(1)
                return re.findall(r'\{"((?:[^"\\]|\\.)*)", (?:"(?:[^"\\]|\\.)*", )?'
                                  r'(SP__\w+)', body)
            core[name] = (rows(ins), rows(outs), rows(props))
        self.assertEqual(sorted(core), sorted(graph_nodes.NODES))
        kinds = {"enum": "SP__PROP_ENUM", "bool": "SP__PROP_BOOL", "int": "SP__PROP_INT",
                 "float": "SP__PROP_FLOAT", "string": "SP__PROP_STRING"}
        for name, spec in graph_nodes.NODES.items():
            ins, outs, props = core[name]
            self.assertEqual(ins, [(s[0], "SP__SOCK_" + s[2]) for s in spec["inputs"]], name)
            self.assertEqual(outs, [(s[0], "SP__SOCK_" + s[2]) for s in spec["outputs"]], name)
            self.assertEqual(sorted(props), sorted((p, kinds[v[0]])
                                                   for p, v in spec["props"].items()), name)
            for p, (kind, items, _) in spec["props"].items():
                if kind == "enum":
                    sym = "%s_%s_items" % (name.lower(), p)
                    got = re.search(r"\b%s\[\] = \{(.*?)\};" % sym, text).group(1)
                    self.assertEqual(re.findall(r'"([^"]*)"', got), list(items), (name, p))


class TestLibrary(TempDirTest):
    def test_library_exports_as_graphs(self):
        """The acceptance library: >= 90 % export without baking or dropping anything, every
        file valid, a re-export and a fresh rebuild are byte-identical, allow-unsupported
        writes <dropped> and warns once per dropped node."""
        mats = LIB.build_library(os.path.join(self.tmp, "images"))
        self.assertGreaterEqual(len(mats), 30)
        db = os.path.join(self.tmp, "db")
        with self.assertRaises(export.ExportError) as cm:
            self.export(db)
        text = cm.exception.details()
        for name, _, supported in LIB.LIBRARY:
            self.assertEqual("material '%s'" % name in text, not supported, (name, text))
        self.assertIn("'Ambient Occlusion'", text)
        self.assertIn("'Toon BSDF'", text)
        r = self.export(db, allow_unsupported=True)
        dropped_warn = [w for w in r.warnings if "dropped" in w]
        self.assertEqual(len(dropped_warn), 2, r.warnings)
        clean = 0
        kinds = {}
        for m in mats:
            mid = dbview.material_info(m).id
            path = os.path.join(db, "materials", mid + ".xml")
            el, g = check_graph_file(self, path)
            kinds[m.name] = "graph" if g is not None else "plain"
            if el.find("graph/dropped") is None:
                clean += 1
        unsupported = [n for n, _, s in LIB.LIBRARY if not s]
        for name in unsupported:
            el = ET.parse(os.path.join(db, "materials", dbview.material_info(
                bpy.data.materials[name]).id + ".xml")).getroot()
            self.assertEqual(len(el.findall("graph/dropped")), 1, name)
        share = clean / len(mats)
        print("\ngraph library: %d materials, %d exported without baking or dropping (%.1f %%), "
              "%d as graphs, %d plain" % (len(mats), clean, 100 * share,
                                          sum(1 for k in kinds.values() if k == "graph"),
                                          sum(1 for k in kinds.values() if k == "plain")))
        self.assertGreaterEqual(share, 0.9)
        self.assertEqual(kinds["Normal Tiles"], "plain")   # exactly the nine parameters
        if xmllint_graph_ok():
            files = sorted(os.path.join(db, "materials", f)
                           for f in os.listdir(os.path.join(db, "materials")))
            p = subprocess.run(["xmllint", "--noout", "--relaxng", RNG] + files,
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
            self.assertEqual(p.returncode, 0, p.stdout)
            # the core reads every file and warns for each dropped node (graph-core merged)
            cli = os.environ.get("SYNTHPIPE_CLI")
            if cli and os.access(cli, os.X_OK):
                p = subprocess.run([cli, "check", "--db", db], stdout=subprocess.PIPE,
                                   stderr=subprocess.STDOUT, text=True)
                self.assertEqual(p.returncode, 0, p.stdout)
                self.assertEqual(len(re.findall(r"warning: material '\w+' lost node", p.stdout)),
                                 2, p.stdout)
        # the same file again: nothing written
        r = self.export(db, allow_unsupported=True)
        self.assertTrue(r.up_to_date, r.written)
        # a fresh build of the library in a new file: byte-identical
        bpy.ops.wm.read_homefile(use_empty=True)
        LIB.build_library(os.path.join(self.tmp, "images2"))
        r = self.export(db, allow_unsupported=True)
        self.assertTrue(r.up_to_date, r.written)

    def test_cli_allow_unsupported(self):
        """The command line: refused with the node and material named, exported with one
        warning per dropped node under --allow-unsupported."""
        LIB.build_library(os.path.join(self.tmp, "images"))
        blend = os.path.join(self.tmp, "lib.blend")
        bpy.ops.wm.save_as_mainfile(filepath=blend)
        db = os.path.join(self.tmp, "db")
        cmd = [bpy.app.binary_path, "-b", "--factory-startup", blend, "--python-exit-code", "1",
               "-P", CLI_SCRIPT, "--", "export", "--db", db, "--no-check", "--only-materials"]
        r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                           timeout=300)
        self.assertEqual(r.returncode, 2, r.stdout)
        self.assertIn("material 'Unsupported Toon': node 'Toon BSDF'", r.stdout)
        r = subprocess.run(cmd + ["--allow-unsupported"], stdout=subprocess.PIPE,
                           stderr=subprocess.STDOUT, text=True, timeout=300)
        self.assertEqual(r.returncode, 0, r.stdout)
        self.assertEqual(len(re.findall(r"^warning: .*dropped", r.stdout, re.M)), 2, r.stdout)


class TestSemantics(TempDirTest):
    def graph_of(self, name):
        images = LIB.make_images(os.path.join(self.tmp, "images"))
        fn = next(f for n, f, _ in LIB.LIBRARY if n == name)
        m, t, out = LIB.new_material(name)
        fn(m, t, out, images)
        return m, graph.build(m)

    def xml_of(self, m):
        files = export_items.Files()
        data = export_items.material_xml(dbview.material_info(m), {}, files, [],
                                   graph=nodes.material_export(m).graph)
        return ET.fromstring(data)

    def node(self, el, label):
        return next(n for n in el.find("graph").findall("node") if n.get("label") == label)

    def values(self, n):
        return {i.get("name"): i.get("value") for i in n.findall("input")}

    def links(self, el):
        return {(l.get("from"), l.get("to")) for l in el.find("graph").findall("link")}

    def test_groups_flattened_with_defaults_and_exposed_inputs(self):
        m, g = self.graph_of("Group Nested")
        self.assertEqual(g.issues, [])
        el = self.xml_of(m)
        # the inner group's unlinked Wear (0.6, set on the inner group node) reaches its Math
        inv = self.node(el, "Group/Group/Math.001")
        self.assertEqual(self.values(inv)["Value_001"], "0.6")
        # the outer group's inputs are exposed: Coat Color (colour), Gloss (float)
        ex = {e.get("name"): e for e in el.find("graph").findall("expose")}
        self.assertEqual(sorted(ex), ["coat_color", "gloss"])
        coat = ex["coat_color"]
        n = next(x for x in el.find("graph").findall("node") if x.get("id") == coat.get("node"))
        self.assertEqual((n.get("type"), n.find("output").get("value")), ("RGB", "0.9 0.7 0.1 1"))
        # ... and feed the inner Principled's Base Color through the flattened groups
        p = self.node(el, "Group/Group/Principled BSDF")
        self.assertIn((coat.get("node") + ".Color", p.get("id") + ".Base Color"), self.links(el))
        self.assertNotIn("Base Color", self.values(p))
        labels = [x.get("label") for x in el.find("graph").findall("node")]
        self.assertFalse(any("Group Input" in l or "Group Output" in l for l in labels))
        # the top-level group of Group Paint: its min/max from the interface
        m2, _ = self.graph_of("Group Paint")
        wear = next(e for e in self.xml_of(m2).find("graph").findall("expose")
                    if e.get("name") == "wear")
        self.assertEqual((wear.get("min"), wear.get("max")), ("0", "1"))

    def test_muted_reroutes_frames_unused(self):
        m, g = self.graph_of("Muted Reroutes")
        el = self.xml_of(m)
        types = sorted(n.get("type") for n in el.find("graph").findall("node"))
        # the muted Math and Invert pass through, reroutes and the frame are gone, the
        # unused Musgrave is not written
        self.assertEqual(types, ["BsdfPrincipled", "TexCoord", "TexNoise"])
        noise = self.node(el, "Noise Texture")
        p = self.node(el, "Principled BSDF")
        tc = self.node(el, "Texture Coordinate")
        self.assertEqual(self.links(el), {
            (tc.get("id") + ".Object", noise.get("id") + ".Vector"),
            (noise.get("id") + ".Color", p.get("id") + ".Base Color"),
            (noise.get("id") + ".Fac", p.get("id") + ".Roughness")})
        # a muted node without a pass-through for the socket: the input keeps its own value
        tree = m.node_tree
        tree.links.remove(next(l for l in tree.links if l.to_node.name == "Muted Multiply"))
        el = self.xml_of(m)
        p = self.node(el, "Principled BSDF")
        self.assertEqual(self.values(p)["Roughness"], "0.5")   # the Math's Value 0.5 passes

    def test_deterministic_ids_whatever_the_creation_order(self):
        """The same tree built in another order (other node creation order, same names)
        gives the same bytes."""
        def build(order):
            bpy.ops.wm.read_homefile(use_empty=True)
            m, t, out = LIB.new_material("Order")
            made = {}
            for name in order:
                typ = {"A": "TexNoise", "B": "TexWave", "C": "MixRGB", "D": "BsdfDiffuse"}[name]
                made[name] = t.n(typ, name=name)
            t.ln(made["A"], "Color", made["C"], "Color1")
            t.ln(made["B"], "Color", made["C"], "Color2")
            t.ln(made["C"], "Color", made["D"], "Color")
            t.ln(made["D"], 0, out, "Surface")
            return ET.tostring(self.xml_of(m))
        self.assertEqual(build("ABCD"), build("DCBA"))
        el = ET.fromstring(build("BDAC"))
        self.assertEqual([n.get("label") for n in el.find("graph").findall("node")],
                         ["A", "B", "C", "D"])

    def test_colour_spaces(self):
        images = LIB.make_images(os.path.join(self.tmp, "images"))
        m, t, out = LIB.new_material("Spaces")
        m.use_fake_user = True
        img = t.n("TexImage", image=images["albedo"])
        em = t.n("Emission")
        t.ln(img, "Color", em, "Color")
        t.ln(em, 0, out, "Surface")
        for name, want in (("sRGB", "srgb"), ("Non-Color", "non-color"), ("Raw", "non-color"),
                           ("Linear", "linear")):
            images["albedo"].colorspace_settings.name = name
            g = graph.build(m)
            self.assertEqual(g.issues, [], name)
            self.assertEqual(next(n for n in g.nodes if n.type == "TexImage").colorspace, want)
        # a colour space the renderer does not decode: converted to linear by Blender
        images["albedo"].colorspace_settings.name = "Filmic Log"
        probs = [p for p in validate.find_problems(dbview.collect(bpy.context.scene,
                                                                    {'MATERIALS'}))
                 if p.id_name == "Spaces"]
        self.assertEqual([p.code for p in probs], ['NODE_WARNING'], probs)
        self.assertIn("image 'tiles_albedo'", probs[0].message)
        self.assertIn("Filmic Log", probs[0].message)
        db = os.path.join(self.tmp, "db")
        m.synthpipe.universal = True
        m.synthpipe.tags.add().name = "x"
        r = self.export(db)
        el = ET.parse(os.path.join(db, "materials", "spaces.xml")).getroot()
        im = el.find("graph/node/image")
        self.assertEqual((im.get("file"), im.get("colorspace")),
                         ("textures/tiles_albedo.linear.exr", "linear"))
        self.assertTrue(self.export(db).up_to_date)     # the conversion is deterministic
        # the conversion path is Blender's colour management without a view transform: an
        # sRGB image converts to the sRGB decoding formula
        import numpy as np
        src = np.array(images["albedo"].pixels[:]).reshape(-1, 4)[:, :3]
        images["albedo"].colorspace_settings.name = "sRGB"
        path = os.path.join(self.tmp, "srgb.exr")
        with open(path, "wb") as f:
            f.write(graph.linear_exr_bytes(images["albedo"]))
        got = bpy.data.images.load(path)
        lin = np.array(got.pixels[:]).reshape(-1, 4)[:, :3]
        want = np.where(src <= 0.04045, src / 12.92, ((src + 0.055) / 1.055) ** 2.4)
        self.assertLess(np.abs(lin - want).max(), 2e-3)
        # Blender 4's names map the same way
        self.assertEqual(graph.COLORSPACES["linear rec.709"], "linear")

    def test_exposed_nodes_and_palette(self):
        m, g = self.graph_of("Painted Exposed")
        self.assertEqual(g.issues, [])
        el = self.xml_of(m)
        ex = {e.get("name"): e.attrib for e in el.find("graph").findall("expose")}
        self.assertEqual(ex["body_color"]["palette"], "1")
        self.assertEqual(ex["body_color"]["socket"], "Color")
        self.assertEqual((ex["gloss"]["min"], ex["gloss"]["max"]), ("0.2", "0.95"))
        self.assertEqual(nodes.material_export(m).kind, 'GRAPH')
        m.synthpipe.palette_input = "gloss"
        self.assertIn("not a colour", " ".join(i.message for i in graph.build(m).errors))
        m.synthpipe.palette_input = "nothing"
        self.assertIn("is not an exposed input", " ".join(i.message
                                                           for i in graph.build(m).errors))
        m.synthpipe.palette_input = ""
        m.synthpipe.exposed[0].node = "Math"
        self.assertIn("only Value and RGB nodes", " ".join(i.message
                                                            for i in graph.build(m).errors))

    def test_plain_principled_kept(self):
        m, t, out = LIB.new_material("Plain")
        p = t.n("BsdfPrincipled", inputs={"Base Color": (0.2, 0.3, 0.4, 1), "Roughness": 0.3})
        t.ln(p, 0, out, "Surface")
        self.assertEqual(nodes.material_export(m).kind, 'PLAIN')
        p.inputs["Clearcoat"].default_value = 0.5    # outside the nine parameters
        self.assertEqual(nodes.material_export(m).kind, 'GRAPH')
        p.inputs["Clearcoat"].default_value = 0.0
        p.distribution = 'MULTI_GGX'
        self.assertEqual(nodes.material_export(m).kind, 'GRAPH')

    def test_bake_is_cached(self):
        """An unsupported value node is baked once; the same tree again (a new file) takes the
        image from the cache; a change upstream bakes again."""
        os.environ["SYNTHPIPE_BAKE_CACHE"] = os.path.join(self.tmp, "cache")
        try:
            def build(distance):
                bpy.ops.wm.read_homefile(use_empty=True)
                m, t, out = LIB.new_material("Baked")
                m.synthpipe.universal = True
                m.synthpipe.tags.add().name = "x"
                m.use_fake_user = True
                tc = t.n("TexCoord")
                ao = t.n("AmbientOcclusion", name="AO", inputs={"Distance": distance})
                t.ln(tc, "Generated", ao, "Color")
                p = t.n("BsdfPrincipled")
                t.ln(ao, "Color", p, "Base Color")
                t.ln(p, 0, out, "Surface")
                return m
            m = build(1.0)
            self.assertEqual([i.node for i in graph.build(m).unsupported()], ["AO"])
            before = dict(nodes.BAKE_STATS)
            self.assertEqual(nodes.bake_nodes(m, resolution=8, samples=1), ["AO"])
            self.assertEqual(nodes.BAKE_STATS["baked"] - before["baked"], 1)
            g = graph.build(m)
            self.assertEqual(g.issues, [])
            tex = next(n for n in g.nodes if n.type == "TexImage")
            self.assertEqual(tex.colorspace, "non-color")
            cached = [f for f in os.listdir(os.environ["SYNTHPIPE_BAKE_CACHE"])
                      if f.endswith(".exr")]
            self.assertEqual(len(cached), 1)
            db = os.path.join(self.tmp, "db")
            self.export(db)
            m = build(1.0)
            before = dict(nodes.BAKE_STATS)
            nodes.bake_nodes(m, resolution=8, samples=1)
            self.assertEqual((nodes.BAKE_STATS["baked"] - before["baked"],
                              nodes.BAKE_STATS["cached"] - before["cached"]), (0, 1))
            self.assertTrue(self.export(db).up_to_date)
            m = build(2.0)    # an input of the baked node changed
            before = dict(nodes.BAKE_STATS)
            nodes.bake_nodes(m, resolution=8, samples=1)
            self.assertEqual(nodes.BAKE_STATS["baked"] - before["baked"], 1)
            nodes.bake_nodes(build(2.0), resolution=16, samples=1)   # another size
            self.assertEqual(nodes.BAKE_STATS["baked"] - before["baked"], 2)
        finally:
            del os.environ["SYNTHPIPE_BAKE_CACHE"]

    def test_render_limits_are_unsupported(self):
        """Settings the renderer refuses at compile time are unsupported nodes at export."""
        images = LIB.make_images(os.path.join(self.tmp, "images"))
        m, t, out = LIB.new_material("Limits")
        img = t.n("TexImage", name="Img", image=images["albedo"])
        at = t.n("Attribute", name="Attr", attribute_name="Col")
        gl = t.n("BsdfGlossy", name="Gloss")
        mix = t.n("MixRGB", name="Mix")
        t.ln(img, "Color", mix, "Color1")
        t.ln(at, "Color", mix, "Color2")
        t.ln(mix, "Color", gl, "Color")
        t.ln(gl, 0, out, "Surface")
        # a colour attribute is the mesh's (exported with it); other attribute types are not
        self.assertEqual(graph.build(m).unsupported(), [])
        at.attribute_type = 'OBJECT'
        self.assertEqual([i.node for i in graph.build(m).unsupported()], ["Attr"])
        at.attribute_type = 'GEOMETRY'
        # every interpolation, extension and projection of Image Texture is rendered
        for prop, value in (("extension", 'EXTEND'), ("extension", 'CLIP'),
                            ("interpolation", 'Closest'), ("interpolation", 'Cubic'),
                            ("projection", 'BOX'), ("projection", 'SPHERE')):
            setattr(img, prop, value)
            self.assertEqual(graph.build(m).unsupported(), [], prop)
        gl.distribution = 'ASHIKHMIN_SHIRLEY'
        self.assertEqual([i.node for i in graph.build(m).unsupported()], ["Gloss"])

    def test_volume_dropped_with_a_warning(self):
        m, t, out = LIB.new_material("Foggy")
        d = t.n("BsdfDiffuse")
        v = t.n("VolumeScatter")
        t.ln(d, 0, out, "Surface")
        t.ln(v, 0, out, "Volume")
        g = graph.build(m)
        self.assertEqual([i.severity for i in g.issues], ['WARNING'])
        self.assertTrue(g.volume_dropped)
        self.assertEqual(self.xml_of(m).find("graph/output").get("volume"), "1")


def _load_builder():
    spec = importlib.util.spec_from_file_location(
        "graph_to_blender", os.path.join(ROOT, "bench", "cycles", "graph_to_blender.py"))
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


class TestRoundTrip(TempDirTest):
    """Cycles is the oracle of the export's flattening: every supported material of the
    library and the material rebuilt from its exported <graph> (bench/cycles/graph_to_blender.py:
    no groups, no reroutes, no muted nodes, curves from their tables) render the same image."""

    def render(self, scene, path):
        scene.render.filepath = path
        bpy.ops.render.render(write_still=True, scene=scene.name)
        img = bpy.data.images.load(path, check_existing=False)
        import numpy as np
        px = np.array(img.pixels[:], dtype=np.float64).reshape(img.size[1], img.size[0], 4)
        bpy.data.images.remove(img)
        return px[..., :3]

    def test_rebuilt_graphs_render_like_the_originals(self):
        import numpy as np
        from mathutils import Vector
        build = _load_builder()
        mats = LIB.build_library(os.path.join(self.tmp, "images"), with_unsupported=False)
        db = os.path.join(self.tmp, "db")
        self.export(db)
        scene = bpy.context.scene
        for o in list(scene.objects):
            bpy.data.objects.remove(o)
        cols, tile = 8, 24
        rows = (len(mats) + cols - 1) // cols
        bpy.ops.mesh.primitive_uv_sphere_add(segments=24, ring_count=12, radius=0.45)
        proto = bpy.context.active_object
        for poly in proto.data.polygons:
            poly.use_smooth = True
        objs = []
        for i, m in enumerate(mats):
            o = proto.copy()
            o.data = proto.data.copy()
            o.data.materials.clear()
            o.data.materials.append(m)
            o.location = (i % cols - (cols - 1) / 2, (rows - 1) / 2 - i // cols, 0)
            scene.collection.objects.link(o)
            objs.append(o)
        bpy.data.objects.remove(proto)
        cam = bpy.data.objects.new("cam", bpy.data.cameras.new("cam"))
        cam.data.type = 'ORTHO'
        cam.data.ortho_scale = cols
        cam.location = (0, 0, 10)
        scene.collection.objects.link(cam)
        scene.camera = cam
        sun = bpy.data.objects.new("sun", bpy.data.lights.new("sun", 'SUN'))
        sun.data.energy = 3.0
        sun.rotation_euler = (0.5, 0.3, 0.2)
        scene.collection.objects.link(sun)
        world = bpy.data.worlds.new("grey")
        world.use_nodes = True
        world.node_tree.nodes["Background"].inputs["Color"].default_value = (0.2, 0.2, 0.2, 1)
        scene.world = world
        r = scene.render
        r.engine = 'CYCLES'
        r.resolution_x, r.resolution_y, r.resolution_percentage = cols * tile, rows * tile, 100
        r.image_settings.file_format = 'OPEN_EXR'
        r.image_settings.color_depth = '32'
        scene.view_settings.view_transform = 'Standard'
        c = scene.cycles
        c.device, c.samples, c.use_denoising, c.seed = 'CPU', 16, False, 7
        c.use_adaptive_sampling = False
        a = self.render(scene, os.path.join(self.tmp, "original.exr"))
        self.assertGreater(a.std(), 0.05)   # spheres of many materials, not an empty picture
        images = {}
        for o, m in zip(objs, mats):
            el = ET.parse(os.path.join(db, "materials", dbview.material_info(m).id
                                       + ".xml")).getroot()
            if el.find("graph") is None:
                continue   # a plain material: scene_to_blender's own path
            o.data.materials[0] = build.build_graph_material("rebuilt " + m.name,
                                                             el.find("graph"), db, images=images)
        b = self.render(scene, os.path.join(self.tmp, "rebuilt.exr"))
        worst = (0.0, None)
        rels = []
        for i, m in enumerate(mats):
            y0 = (rows - 1 - i // cols) * tile   # pixels from the bottom row up
            x0 = (i % cols) * tile
            ta, tb = a[y0:y0 + tile, x0:x0 + tile], b[y0:y0 + tile, x0:x0 + tile]
            rel = np.abs(ta - tb).mean() / max(ta.mean(), 1e-3)
            rels.append((rel, m.name))
            if rel > worst[0]:
                worst = (rel, m.name)
            self.assertLess(rel, 0.01, "%s: rebuilt graph differs by %.4f (relative MAD)"
                            % (m.name, rel))
        print("\nround trip: %d materials, worst relative MAD %.2e (%s); next: %s"
              % (len(mats), worst[0], worst[1], ", ".join(
                  "%s %.1e" % (n, r) for r, n in sorted(rels, reverse=True)[1:4])))


class TestAgreementKit(TempDirTest):
    def test_agreement_database_and_scenarios(self):
        """gen_graph_materials --agreement: the library with a ball and a floor model and one
        scenario per material (the Cycles agreement scenes of issue 10); synthpipe check reads
        them once the core reads graphs."""
        mats = LIB.build_library(os.path.join(self.tmp, "images"), with_unsupported=False)
        LIB.add_agreement_models()
        db = os.path.join(self.tmp, "db")
        r = export.export_database(bpy.context.scene, db, check=False, log=lambda *a: None)
        self.assertEqual((r.counts["materials"], r.counts["models"]), (len(mats) + 1, 2))
        folder = os.path.join(self.tmp, "scenarios")
        LIB.write_agreement_scenarios(mats, folder)
        names = sorted(os.listdir(folder))
        self.assertEqual(len(names), len(mats))
        # the soft-light variant: the same scenes (only the lights and the image size
        # differ), <id>-soft.xml beside the default ones
        soft = LIB.write_agreement_scenarios(mats, folder, "soft", (48, 36))
        self.assertEqual(len(soft), len(mats))
        for path in soft:
            base = path[:-len("-soft.xml")] + ".xml"
            a, b = ET.parse(base).getroot(), ET.parse(path).getroot()
            self.assertEqual(b.get("name"), a.get("name") + "_soft")
            self.assertEqual((b.find("image").get("width"), b.find("image").get("height")),
                             ("48", "36"))
            for tag in ("sampling", "object", "camera"):
                self.assertEqual([ET.tostring(e) for e in a.findall(tag)],
                                 [ET.tostring(e) for e in b.findall(tag)], tag)
            lights = {l.get("name"): l for l in b.findall("light")}
            self.assertEqual(sorted(lights), ["fill", "sun"])
            self.assertEqual(lights["sun"].find("angle/fixed").get("value"), "20")
            self.assertEqual(lights["fill"].get("type"), "area")
            self.assertEqual(lights["fill"].find("size/fixed").get("value"), "1.5")
        self.assertRaises(ValueError, LIB.write_agreement_scenarios, mats, folder, "dim")
        names = sorted(os.listdir(folder))
        self.assertEqual(len(names), 2 * len(mats))
        ball = ET.parse(os.path.join(db, "models", "graph_ball.xml")).getroot()
        self.assertEqual(ball.find("slot").get("tags"), "graph")
        cli = os.environ.get("SYNTHPIPE_CLI")
        if xmllint_graph_ok() and cli and os.access(cli, os.X_OK):
            p = subprocess.run([cli, "check", "--db", db] + sum(
                (["--scenario", os.path.join(folder, n)] for n in names), []),
                stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
            self.assertEqual(p.returncode, 0, p.stdout)


class _Sock:
    def __init__(self, identifier, type_, value, hide_value=False):
        self.identifier = self.name = identifier
        self.type = type_
        self.default_value = value
        self.enabled = True
        self.hide_value = hide_value
        self.links = []
        self.is_linked = False


class _Node:
    """A stand-in for a Blender 4.x Principled BSDF v2 (its socket identifiers)."""
    bl_idname = "ShaderNodeBsdfPrincipled"
    bl_label = "Principled BSDF"
    type = 'BSDF_PRINCIPLED'
    mute = False
    distribution = 'GGX'
    subsurface_method = 'RANDOM_WALK'

    def __init__(self, name, inputs):
        self.name = name
        self.inputs = inputs
        self.outputs = [_Sock("BSDF", 'SHADER', None)]


class TestBlender4Names(unittest.TestCase):
    """The translation of Blender 4.x names, with simulated 4.x sockets (Blender 4 itself is
    not tested: docs/format-graph.md#blender-versions)."""

    def test_principled_v2_sockets_translated(self):
        node = _Node("P4", [
            _Sock("Base Color", 'RGBA', (0.8, 0.2, 0.1, 1.0)),
            _Sock("Specular IOR Level", 'VALUE', 0.5),
            _Sock("IOR", 'VALUE', 1.5),
            _Sock("Emission Color", 'RGBA', (1.0, 1.0, 1.0, 1.0)),
            _Sock("Emission Strength", 'VALUE', 0.0),
            _Sock("Transmission Weight", 'VALUE', 0.25),
            _Sock("Coat Weight", 'VALUE', 0.5),
            _Sock("Coat IOR", 'VALUE', 1.5),
            _Sock("Thin Film Thickness", 'VALUE', 10.0),
            _Sock("Normal", 'VECTOR', (0.0, 0.0, 0.0), hide_value=True),
        ])
        saved = graph.BLENDER_4
        graph.BLENDER_4 = True
        try:
            b = graph._Builder(None, {})
            g = b.gnode((), node, 0)
        finally:
            graph.BLENDER_4 = saved
        vals = {i: v for i, _, v in g.inputs}
        self.assertEqual(vals["Emission"], (1.0, 1.0, 1.0, 1.0))
        self.assertEqual(vals["Transmission"], (0.25,))
        self.assertEqual(vals["Clearcoat"], (0.5,))
        # 4.x level 0.5 at IOR 1.5 is F0 = 0.04, the 3.4 Specular 0.5
        self.assertAlmostEqual(vals["Specular"][0], 0.5, places=6)
        self.assertNotIn("Normal", vals)
        self.assertFalse(any(k.startswith(("Coat", "Thin")) for k in vals))
        msgs = " ".join(i.message for i in b.graph.issues)
        self.assertIn("Thin Film Thickness", msgs)    # used: ignored with a warning
        self.assertNotIn("Coat IOR", msgs)            # at Blender 4's default: nothing lost
        self.assertEqual(graph.node_type(type("N", (), {"bl_idname": "ShaderNodeBsdfSheen"})),
                         "BsdfVelvet")
