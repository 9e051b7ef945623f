# SPDX-License-Identifier: GPL-3.0-or-later
"""Models as artists have them (issue 10, item 4): hierarchies, unapplied transforms,
instanced meshes, collection instances, imports from glTF / OBJ / Collada, Prepare Model,
the UV check, the glTF importer on numpy 1.24.

The oracle is Blender itself: the exported .spm triangles are compared with Blender's
world-space evaluation of the same model (``depsgraph.object_instances``: every object and
instance with its final world matrix), triangle by triangle (positions, winding and the
slot's material), and with the scene the files were made from; the rendered instance pass
of ``synthpipe render`` is compared with the model's triangles projected by the scene's
camera (rasterized here at the pixel centres).
"""

import json
import math
import os
import shutil
import subprocess
import tempfile
import unittest
import xml.etree.ElementTree as ET

import bpy
import numpy as np
from mathutils import Matrix

import synthpipe
from synthpipe import dbview, export, importers, models, prepare, validate
from support import ROOT, CLI, find_cli, reset, work_dir

ALBEDO = os.path.join(ROOT, "materials_db", "textures", "wood_grain_albedo.png")
CLI_SCRIPT = os.path.join(ROOT, "addon", "cli.py")


# --------------------------------------------------------------------------- scene


def plain_material(name, color):
    m = bpy.data.materials.new(name)
    m.use_nodes = True
    bsdf = next(n for n in m.node_tree.nodes if n.type == 'BSDF_PRINCIPLED')
    bsdf.inputs["Base Color"].default_value = tuple(color) + (1.0,)
    m.diffuse_color = tuple(color) + (1.0,)
    return m


def cube_mesh(name, size, mats, slot1_faces=()):
    """A cube mesh (with UVs) of the given size (x, y, z), not linked to the scene."""
    bpy.ops.mesh.primitive_cube_add(size=1.0)
    tmp = bpy.context.active_object
    me = tmp.data
    me.name = name
    me.transform(Matrix.Diagonal(tuple(size) + (1.0,)))
    for m in mats:
        me.materials.append(m)
    for i, p in enumerate(me.polygons):
        p.material_index = 1 if i in slot1_faces else 0
    bpy.data.objects.remove(tmp)
    return me


def link(obj, coll=None):
    (coll or bpy.context.scene.collection).objects.link(obj)
    return obj


def build_chair():
    """The source scene: an empty root 'Chair' (moved, turned 30° about Z, scaled 1.5) with a
    seat (own mesh, two materials, non-uniform scale), four legs sharing one mesh (linked
    data, two of them tilted), and a back with a badge (a nested child).  Three materials:
    seat, frame, paint.  Returns the root."""
    reset()
    seat_m = plain_material("seat", (0.8, 0.5, 0.2))
    frame_m = plain_material("frame", (0.3, 0.3, 0.35))
    paint_m = plain_material("paint", (0.7, 0.1, 0.1))
    root = link(bpy.data.objects.new("Chair", None))
    root.location = (2.0, 1.0, 0.5)
    root.rotation_euler = (0.0, 0.0, math.radians(30))
    root.scale = (1.5, 1.5, 1.5)
    seat = link(bpy.data.objects.new("Seat", cube_mesh("SeatMesh", (1, 1, 1),
                                                        [seat_m, frame_m], (0, 1))))
    seat.parent = root
    seat.location = (0, 0, 0.45)
    seat.scale = (0.45, 0.42, 0.05)
    leg_me = cube_mesh("LegMesh", (0.04, 0.04, 0.45), [frame_m])
    for i, (x, y) in enumerate(((-0.2, -0.18), (0.2, -0.18), (-0.2, 0.18), (0.2, 0.18))):
        leg = link(bpy.data.objects.new("Leg%d" % i, leg_me))
        leg.parent = root
        leg.location = (x, y, 0.225)
        if y < 0:
            leg.rotation_euler = (math.radians(-6), 0, 0)
    back = link(bpy.data.objects.new("Back", cube_mesh("BackMesh", (0.45, 0.03, 0.4),
                                                        [paint_m])))
    back.parent = root
    back.location = (0, 0.2, 0.72)
    back.rotation_euler = (math.radians(-10), 0, 0)
    badge = link(bpy.data.objects.new("Badge", cube_mesh("BadgeMesh", (0.1, 0.02, 0.06),
                                                          [paint_m, seat_m], (4,))))
    badge.parent = back
    badge.location = (0, -0.03, 0.05)
    bpy.context.view_layer.update()
    return root


# --------------------------------------------------------------------------- oracles


def _np(m):
    return np.array([list(r) for r in m], dtype=np.float64)


def blender_soup(root):
    """Blender's world-space evaluation of the model of ``root``: (triangles (T, 3, 3) in
    model space = world minus the root's location, material name per triangle).  Every
    object instance of the depsgraph that is the root, a descendant, or an instance made by
    one of them; the triangles counter-clockwise as Blender has them (mirrored matrices
    reversed, as Blender's renderers flip them)."""
    dg = bpy.context.evaluated_depsgraph_get()
    members = {root.name} | {o.name for o in root.children_recursive}
    shift = _np(root.matrix_world)[:3, 3]
    tris, names = [], []
    for inst in dg.object_instances:
        ob = inst.object
        owner = inst.parent.original.name if inst.is_instance and inst.parent else \
            ob.original.name
        if owner not in members or ob.type != 'MESH':
            continue
        if not inst.is_instance and ob.original.hide_render and ob.original != root:
            continue
        me = ob.to_mesh()
        try:
            me.calc_loop_triangles()
            co = np.empty(len(me.vertices) * 3, dtype=np.float32)
            me.vertices.foreach_get("co", co)
            co = co.reshape(-1, 3).astype(np.float64)
            m = _np(inst.matrix_world)
            w = co @ m[:3, :3].T + m[:3, 3] - shift
            vi = np.empty(len(me.loop_triangles) * 3, dtype=np.int32)
            me.loop_triangles.foreach_get("vertices", vi)
            vi = vi.reshape(-1, 3)
            if np.linalg.det(m[:3, :3]) < 0:
                vi = vi[:, [0, 2, 1]]
            mi = np.empty(len(me.loop_triangles), dtype=np.int32)
            me.loop_triangles.foreach_get("material_index", mi)
            slots = ob.material_slots
            for t, k in zip(vi, mi):
                tris.append(w[t])
                mat = slots[min(k, len(slots) - 1)].material if len(slots) else None
                names.append(mat.name if mat is not None else None)
        finally:
            ob.to_mesh_clear()
    return np.array(tris).reshape(-1, 3, 3), names


def read_spm(path):
    with open(path, "rb") as f:
        data = f.read()
    assert data[:8] == b"SPMESH1\0"
    version, flags, V, T, S = np.frombuffer(data, "<u4", 5, 8)
    off = 28
    pos = np.frombuffer(data, "<f4", 3 * V, off).reshape(-1, 3)
    off += 12 * V
    nrm = uv = None
    if flags & 1:
        nrm = np.frombuffer(data, "<f4", 3 * V, off).reshape(-1, 3)
        off += 12 * V
    if flags & 2:
        uv = np.frombuffer(data, "<f4", 2 * V, off).reshape(-1, 2)
        off += 8 * V
    idx = np.frombuffer(data, "<u4", 3 * T, off).reshape(-1, 3)
    off += 12 * T
    slots = np.frombuffer(data, "<u2", T, off)
    return dict(pos=pos, nrm=nrm, uv=uv, idx=idx, slots=slots, slot_count=int(S))


def exported(db, model_id):
    """(triangles (T,3,3), slot name per triangle, spm dict, model element) of a model."""
    el = ET.parse(os.path.join(db, "models", model_id + ".xml")).getroot()
    spm = read_spm(os.path.join(db, el.find("mesh").get("file")))
    slot_names = [s.get("name") for s in el.findall("slot")]
    tris = spm["pos"][spm["idx"]].astype(np.float64)
    return tris, [slot_names[s] for s in spm["slots"]], spm, el


def _canon(tri):
    """The cyclic rotation of a triangle starting at its smallest vertex (winding kept)."""
    k = min(range(3), key=lambda i: tuple(np.round(tri[i], 4)))
    return np.roll(tri, -k, axis=0)


def match_soups(test, got, got_names, want, want_names, tol, name_map=None):
    """Every triangle of ``got`` equals one of ``want`` (same winding, within tol), one to
    one, with the same material (got slot name -> want material name via name_map)."""
    from scipy.spatial import cKDTree
    test.assertEqual(len(got), len(want), "triangle count")
    cw = want.mean(axis=1)
    tree = cKDTree(cw)
    used = np.zeros(len(want), dtype=bool)
    worst = 0.0
    for i, t in enumerate(got):
        cands = tree.query_ball_point(t.mean(axis=0), r=max(4 * tol, 1e-6))
        best, bd = None, np.inf
        for j in cands:
            if used[j]:
                continue
            d = float(np.abs(_canon(t) - _canon(want[j])).max())
            if d < bd:
                best, bd = j, d
        test.assertIsNotNone(best, "triangle %d %s has no counterpart" % (i, t.tolist()))
        test.assertLessEqual(bd, tol, "triangle %d differs by %g (winding or position)"
                             % (i, bd))
        used[best] = True
        worst = max(worst, bd)
        if name_map is not None:
            test.assertEqual(name_map(got_names[i]), want_names[best], "triangle %d" % i)
    return worst


def match_surface(test, got, got_names, want, want_names, tol):
    """The same surface up to the triangulation (an exporter may split a quad along the
    other diagonal): every vertex of one is a vertex of the other (within tol), and every
    material covers the same area (relative 1e-4)."""
    from scipy.spatial import cKDTree
    a, b = got.reshape(-1, 3), want.reshape(-1, 3)
    for x, y, what in ((a, b, "exported"), (b, a, "source")):
        d, _ = cKDTree(y).query(x)
        test.assertLessEqual(float(d.max()), tol, "a %s vertex has no counterpart" % what)

    def areas(tris, names):
        ar = 0.5 * np.linalg.norm(np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0]),
                                  axis=1)
        out = {}
        for n, x in zip(names, ar):
            out[n] = out.get(n, 0.0) + float(x)
        return out
    ga, wa = areas(got, got_names), areas(want, want_names)
    test.assertEqual(sorted(ga), sorted(wa))
    for k in wa:
        test.assertAlmostEqual(ga[k], wa[k], delta=1e-4 * wa[k] + 1e-9, msg=k)


def rasterize(tris, cam_to_world, fov_deg, width, height):
    """Coverage mask at the pixel centres of the triangles seen by a pinhole camera (the
    projection of docs/format-scene.md: horizontal fov, -Z forward, +Y up)."""
    w2c = np.linalg.inv(cam_to_world)
    p = tris.reshape(-1, 3) @ w2c[:3, :3].T + w2c[:3, 3]
    f = (width / 2.0) / math.tan(math.radians(fov_deg) / 2)
    z = -p[:, 2]
    x = f * p[:, 0] / z + width / 2.0
    y = height / 2.0 - f * p[:, 1] / z
    q = np.stack([x, y], axis=1).reshape(-1, 3, 2)
    mask = np.zeros((height, width), dtype=bool)
    jj, ii = np.mgrid[0:height, 0:width]
    cx, cy = ii + 0.5, jj + 0.5
    for a, b, c in q:
        x0, x1 = max(int(min(a[0], b[0], c[0])), 0), min(int(max(a[0], b[0], c[0])) + 1, width)
        y0, y1 = max(int(min(a[1], b[1], c[1])), 0), min(int(max(a[1], b[1], c[1])) + 1, height)
        if x0 >= x1 or y0 >= y1:
            continue
        px, py = cx[y0:y1, x0:x1], cy[y0:y1, x0:x1]
        e0 = (b[0] - a[0]) * (py - a[1]) - (b[1] - a[1]) * (px - a[0])
        e1 = (c[0] - b[0]) * (py - b[1]) - (c[1] - b[1]) * (px - b[0])
        e2 = (a[0] - c[0]) * (py - c[1]) - (a[1] - c[1]) * (px - c[0])
        inside = ((e0 >= 0) & (e1 >= 0) & (e2 >= 0)) | ((e0 <= 0) & (e1 <= 0) & (e2 <= 0))
        mask[y0:y1, x0:x1] |= inside
    return mask


SCENARIO = """<?xml version="1.0" encoding="UTF-8"?>
<scenario format="1" name="models">
  <sampling samples="2" seed="3" sequence="sobol"/>
  <image width="96" height="72" spp="1"/>
  <object name="object">
    <model ids="{model}"/>
    <material slot="*"/>
  </object>
  <camera>
    <azimuth><uniform min="20" max="200"/></azimuth>
    <elevation><fixed value="8"/></elevation>
    <distance><fixed value="{distance}"/></distance>
    <target_x><fixed value="{cx}"/></target_x>
    <target_y><fixed value="{cy}"/></target_y>
    <target_z><fixed value="{cz}"/></target_z>
    <fov><fixed value="40"/></fov>
  </camera>
</scenario>
"""


def finish_roles(test, extra=()):
    """The artist's step after an import: the imported materials become the database's
    (seat and frame: dummy placeholders with tags, paint: a fixed finished material), and
    two finished materials fill the dummies."""
    for m in list(bpy.data.materials):
        base = m.name.split(".")[0]
        for suffix in ("-material", "_material"):
            if base.endswith(suffix):
                base = base[:-len(suffix)]
        if base in ("seat", "frame"):
            m.synthpipe.role = 'DUMMY'
            m.synthpipe.dummy_tags.add().name = "wood" if base == "seat" else "metal"
            m.use_fake_user = True
    for name, tag, color in (("Oak", "wood", (0.6, 0.4, 0.2)), ("Steel", "metal",
                                                               (0.5, 0.5, 0.55))):
        m = plain_material(name, color)
        m.synthpipe.universal = True
        m.synthpipe.tags.add().name = tag
        m.use_fake_user = True
    c = bpy.context.scene.synthpipe.classes.add()
    c.name, c.class_id = "chair", 1


def base_name(name):
    """'seat-material.001' -> 'seat' (the names the importers give the materials)."""
    b = name.split(".")[0]
    for suffix in ("-material", "_material"):
        if b.endswith(suffix):
            b = b[:-len(suffix)]
    return b


class ModelTest(unittest.TestCase):
    def setUp(self):
        self.tmp, self._rm = work_dir(self.id().split(".")[-1])

    def tearDown(self):
        if self._rm:
            shutil.rmtree(self.tmp, ignore_errors=True)

    def export(self, db, **kw):
        kw.setdefault("cli", CLI)
        kw.setdefault("check", CLI is not None)
        r = export.export_database(bpy.context.scene, db, log=lambda *a: None, **kw)
        if CLI is not None:
            self.assertEqual(r.check_status, 0, r.check_output)
        return r

    def check_model(self, db, root, model_id, source=None):
        """The export of the model of ``root`` equals Blender's world-space evaluation (and the
        source scene's, up to a translation) triangle for triangle, with its slots; returns
        the exported triangles."""
        got, got_names, spm, el = exported(db, model_id)
        want, want_names = blender_soup(root)
        names = [s.name for s in dbview.object_slots(root)]
        mats = [m for (_, _, m) in models.assign_slots(models.parts(root)[0])]
        slot_mat = {n: (m.name if m is not None else None) for n, m in zip(names, mats)}
        self.assertEqual([s.get("name") for s in el.findall("slot")], names)
        self.assertEqual(spm["slot_count"], len(names))
        match_soups(self, got, got_names, want, want_names, 2e-5, slot_mat.get)
        # the front of every triangle is where its vertex normals point
        ng = np.cross(got[:, 1] - got[:, 0], got[:, 2] - got[:, 0])
        area = np.linalg.norm(ng, axis=1) > 1e-10
        vn = spm["nrm"][spm["idx"]].sum(axis=1)
        self.assertTrue(np.all(np.einsum("ij,ij->i", ng, vn)[area] > 0), "winding")
        if source is not None:
            s_tris, s_names = source
            lo_g, lo_s = got.reshape(-1, 3).min(axis=0), s_tris.reshape(-1, 3).min(axis=0)
            match_surface(self, got - lo_g, [base_name(slot_mat[n]) for n in got_names],
                          s_tris - lo_s, s_names, 2e-4)
        return got

    def check_render(self, db, model_id, tris):
        """synthpipe sample + render: the instance pass covers what the model's triangles
        (Blender's evaluation) cover seen from the scene's camera, and the per-frame box is
        their box."""
        if CLI is None:
            self.skipTest("synthpipe program not found (set SYNTHPIPE_CLI)")
        import cv2
        lo, hi = tris.reshape(-1, 3).min(axis=0), tris.reshape(-1, 3).max(axis=0)
        c = (lo + hi) / 2
        scen = os.path.join(self.tmp, "scenario.xml")
        with open(scen, "w") as f:
            f.write(SCENARIO.format(model=model_id, distance=4.0 * float(np.max(hi - lo)),
                                    cx=c[0], cy=c[1], cz=c[2]))
        scenes, images = os.path.join(self.tmp, "scenes"), os.path.join(self.tmp, "images")
        for cmd in ([CLI, "sample", scen, "--db", db, "--out", scenes, "--quiet"],
                    [CLI, "render", scenes, "--db", db, "--out", images, "--spp", "1",
                     "--threads", "2", "--quiet"]):
            r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                               timeout=300)
            self.assertEqual(r.returncode, 0, r.stdout)
        for k in range(2):
            name = "scene_%08d" % k
            sc = ET.parse(os.path.join(scenes, name + ".xml")).getroot()
            cam = sc.find("camera")
            m = np.array([float(x) for x in cam.find("matrix").text.split()]).reshape(4, 4)
            ob = sc.find("object")
            t = np.array([float(x) for x in ob.find("transform").text.split()]).reshape(4, 4)
            world = tris.reshape(-1, 3) @ t[:3, :3].T + t[:3, 3]
            img = sc.find("image")
            W, H = int(img.get("width")), int(img.get("height"))
            want = rasterize(world.reshape(-1, 3, 3), m, float(cam.get("fov")), W, H)
            inst = cv2.imread(os.path.join(images, name + "_instance.png"), cv2.IMREAD_UNCHANGED)
            got = inst > 0
            diff = int(np.count_nonzero(got != want))
            print("%s %s: %d of %d model pixels differ from the projected triangles"
                  % (self.id().split(".")[-1], name, diff, int(want.sum())))
            self.assertGreater(int(want.sum()), 200)
            # pixel centres on an edge may fall either way: at most a few pixels differ
            self.assertLessEqual(diff, 2,
                                 "%s: %d of %d pixels differ" % (name, diff, int(want.sum())))
            with open(os.path.join(images, name + ".json")) as f:
                meta = json.load(f)
            ys, xs = np.nonzero(want)
            box = [int(xs.min()), int(ys.min()), int(xs.max() - xs.min() + 1),
                   int(ys.max() - ys.min() + 1)]
            got_box = meta["objects"][0]["bbox"]
            self.assertTrue(all(abs(a - b) <= 1 for a, b in zip(got_box, box)),
                            (got_box, box))
            # upright: seen from the side (elevation 8°) the chair, 1.38 m tall and at most
            # 0.95 m wide, makes a picture taller than wide (lying, it would not)
            self.assertGreater(box[3], box[2])


# --------------------------------------------------------------------------- the tests


class TestHierarchyExport(ModelTest):
    def test_hierarchy_transforms_instances(self):
        root = build_chair()
        # a mirrored part (negative scale) and a collection instance as parts as well
        mirror = link(bpy.data.objects.new("Mirror", cube_mesh(
            "MirrorMesh", (0.1, 0.05, 0.08), [bpy.data.materials["paint"]])))
        mirror.parent = root
        mirror.location = (0.3, -0.25, 0.5)
        mirror.scale = (-1.0, 1.0, 1.0)
        mirror.data.vertices[0].co.x -= 0.03   # not symmetric: the mirroring shows
        lib = bpy.data.collections.new("Cushions")
        bpy.context.scene.collection.children.link(lib)
        cushion = link(bpy.data.objects.new("Cushion", cube_mesh(
            "CushionMesh", (0.3, 0.3, 0.04), [bpy.data.materials["seat"]])), lib)
        cushion.location = (10, 0, 0)
        lib.instance_offset = (10, 0, 0)
        inst = link(bpy.data.objects.new("CushionInstance", None))
        inst.instance_type = 'COLLECTION'
        inst.instance_collection = lib
        inst.parent = root
        inst.location = (0, 0, 0.5)
        inst.rotation_euler = (0, 0, math.radians(15))
        light = link(bpy.data.objects.new("Lamp", bpy.data.lights.new("Lamp", 'POINT')))
        light.parent = root
        hidden = link(bpy.data.objects.new("Helper", cube_mesh("HelperMesh", (2, 2, 2), [])))
        hidden.parent = root
        hidden.hide_render = True
        finish_roles(self)
        root.synthpipe.export = True
        root.synthpipe.semantic_class = "chair"
        bpy.context.view_layer.update()
        ps, skipped = models.parts(root)
        self.assertEqual([p.label for p in ps],
                         ["Back", "Badge", "CushionInstance > Cushion", "Leg0", "Leg1",
                          "Leg2", "Leg3", "Mirror", "Seat"])
        self.assertEqual(sorted(s.obj.name for s in skipped), ["Helper", "Lamp"])
        probs = validate.problems(bpy.context.scene)
        self.assertEqual(validate.errors(probs), [], probs)
        skipped_msgs = [str(p) for p in probs if p.code == 'PART_SKIPPED']
        self.assertTrue(any("'Lamp'" in m and "light" in m for m in skipped_msgs), skipped_msgs)
        self.assertTrue(any("'Helper'" in m and "hidden" in m for m in skipped_msgs))
        # slots: the materials of the parts, each once (four legs: one 'frame' slot)
        self.assertEqual([s.name for s in dbview.object_slots(root)],
                         ["paint", "seat", "frame"])
        db = os.path.join(self.tmp, "db")
        r = self.export(db)
        self.assertTrue(any("Lamp" in w for w in r.warnings), r.warnings)
        got = self.check_model(db, root, "chair")
        # 9 parts x 12 triangles
        self.assertEqual(len(got), 9 * 12)
        # unapplied rotation and scale are in: the chair is 1.5 x its authored height
        ext = got.reshape(-1, 3).max(axis=0) - got.reshape(-1, 3).min(axis=0)
        self.assertAlmostEqual(float(ext[2]), 1.5 * (0.72 + 0.4 / 2 * math.cos(
            math.radians(10)) + 0.03 / 2 * math.sin(math.radians(10))), delta=2e-3)
        self.check_render(db, "chair", got)

    def test_lone_object_unchanged_and_shared_meshes(self):
        """A lone object without rotation or scale exports exactly what it did before
        (object space, the very bytes of meshio.mesh_arrays); two models with the same
        mesh share one file; a rotated lone object is exported as it looks."""
        from synthpipe import meshio
        reset()
        finish_roles(self)
        seat = bpy.data.materials["Oak"]
        me = cube_mesh("Box", (0.5, 0.3, 0.2), [seat])
        a = link(bpy.data.objects.new("BoxA", me))
        b = link(bpy.data.objects.new("BoxB", me))
        c = link(bpy.data.objects.new("BoxC", me))
        a.location, b.location, c.location = (0, 0, 0), (3, 2, 1), (6, 0, 0)
        c.rotation_euler = (math.radians(90), 0, 0)
        c.scale = (2, 2, 2)
        for o in (a, b, c):
            o.synthpipe.export = True
            o.synthpipe.semantic_class = "box"
        bpy.context.view_layer.update()
        probs = validate.problems(bpy.context.scene)
        self.assertEqual(validate.errors(probs), [])
        db = os.path.join(self.tmp, "db")
        self.export(db)
        dg = bpy.context.evaluated_depsgraph_get()
        pos, nrm, uvs, idx, slots = meshio.mesh_arrays(a, dg, 1)
        with open(os.path.join(db, "meshes", "boxa.spm"), "rb") as f:
            self.assertEqual(f.read(), meshio.spm_bytes(pos, idx, slots, 1, nrm, uvs))
        files = {o: ET.parse(os.path.join(db, "models", o + ".xml")).getroot()
                 .find("mesh").get("file") for o in ("boxa", "boxb", "boxc")}
        self.assertEqual(files, {"boxa": "meshes/boxa.spm", "boxb": "meshes/boxa.spm",
                                 "boxc": "meshes/boxc.spm"})
        self.assertFalse(os.path.exists(os.path.join(db, "meshes", "boxb.spm")))
        got = self.check_model(db, c, "boxc")
        ext = got.reshape(-1, 3).max(axis=0) - got.reshape(-1, 3).min(axis=0)
        np.testing.assert_allclose(ext, [1.0, 0.4, 0.6], atol=1e-6)   # turned up, scaled

    def test_shared_meshes_evaluated_once_same_bytes(self):
        """Parts sharing a mesh (no modifiers) are evaluated once and transformed per part:
        the same bytes as with a copy of the mesh per part."""
        from synthpipe import meshio
        root = build_chair()
        finish_roles(self)
        root.synthpipe.export = True
        root.synthpipe.semantic_class = "chair"
        bpy.context.view_layer.update()
        calls = []
        real = meshio.mesh_arrays

        def counting(obj, dg, k):
            calls.append(obj.name)
            return real(obj, dg, k)
        meshio.mesh_arrays = counting
        try:
            dg = bpy.context.evaluated_depsgraph_get()
            a = meshio.spm_bytes(*(lambda p, nr, uv, i, sl: (p, i, sl, 3, nr, uv))(
                *models.model_arrays(root, dg)))
            self.assertEqual(sorted(calls), ["Back", "Badge", "Leg0", "Seat"])
            for leg in ("Leg1", "Leg2", "Leg3"):
                bpy.data.objects[leg].data = bpy.data.objects[leg].data.copy()
            dg = bpy.context.evaluated_depsgraph_get()
            calls.clear()
            b = meshio.spm_bytes(*(lambda p, nr, uv, i, sl: (p, i, sl, 3, nr, uv))(
                *models.model_arrays(root, dg)))
            self.assertEqual(len(calls), 7)   # every part (seat, 4 legs, back, badge)
        finally:
            meshio.mesh_arrays = real
        self.assertEqual(a, b)

    def test_parts_without_faces_and_empty_roots(self):
        reset()
        finish_roles(self)
        frame = bpy.data.materials["Steel"]
        root = link(bpy.data.objects.new("Rack", None))
        root.synthpipe.export = True
        root.synthpipe.semantic_class = "shelf"
        probs = validate.problems(bpy.context.scene)
        self.assertIn("an empty without parts", " ".join(str(p) for p in probs
                                                          if p.code == 'NOT_GEOMETRY'))
        box = link(bpy.data.objects.new("Box", cube_mesh("BoxM", (0.5, 0.5, 1.0), [frame])))
        box.parent = root
        curve = bpy.data.curves.new("Wire", 'CURVE')
        curve.dimensions = '3D'
        sp = curve.splines.new('POLY')
        sp.points.add(1)
        sp.points[1].co = (0.3, 0, 0.5, 1)
        wire = link(bpy.data.objects.new("Wire", curve))
        wire.data.materials.append(frame)
        wire.parent = root
        text = link(bpy.data.objects.new("Label", bpy.data.curves.new("Label", 'FONT')))
        text.data.body = "A"
        text.data.materials.append(frame)
        text.parent = root
        nomat = link(bpy.data.objects.new("NoMat", cube_mesh("NoMatM", (0.1, 0.1, 0.1), [])))
        nomat.parent = root
        probs = validate.problems(bpy.context.scene)
        self.assertIn("part 'NoMat' has no material slots",
                      " ".join(str(p) for p in validate.errors(probs)))
        bpy.data.objects.remove(nomat)
        # a mesh part that makes instances of another object (vertex instancing)
        dots = link(bpy.data.objects.new("Dots", cube_mesh("DotsM", (0.2, 0.2, 0.2), [frame])))
        dots.parent = root
        dot = link(bpy.data.objects.new("Dot", cube_mesh("DotM", (0.02, 0.02, 0.02), [frame])))
        dot.parent = dots
        dots.instance_type = 'VERTS'
        bpy.context.view_layer.update()
        probs = validate.problems(bpy.context.scene)
        self.assertEqual(validate.errors(probs), [])
        self.assertIn("'Wire' is not exported: a curve without extrusion",
                      " ".join(str(p) for p in probs if p.code == 'PART_SKIPPED'))
        db = os.path.join(self.tmp, "db")
        r = self.export(db)
        self.assertTrue(any("'Wire'" in w and "no faces" in w for w in r.warnings), r.warnings)
        self.assertTrue(any("instances made by 'Dots'" in w for w in r.warnings), r.warnings)
        self.assertTrue(any("'Dot' is not exported: instanced at the vertices" in w
                            for w in r.warnings), r.warnings)
        bpy.data.objects.remove(dot)
        bpy.data.objects.remove(dots)
        r = self.export(db)
        got, names, spm, el = exported(db, "rack")
        text_tris = blender_soup(root)[0]
        # the box (12 triangles) and the letter (its filled outline) are in, the wire is not
        self.assertGreater(len(got), 12)
        self.assertEqual(len(got), len(text_tris))


class TestPreviewOfHierarchies(ModelTest):
    def test_randomizer_check_copies_every_part(self):
        """The randomizer check of a hierarchy: a linked duplicate of every part, placed as the
        part is, its dummy slots switched to the variant's materials; the render preview
        frames the whole model."""
        from synthpipe import native_preview, preview
        root = build_chair()
        finish_roles(self)
        root.synthpipe.export = True
        root.synthpipe.semantic_class = "chair"
        bpy.context.view_layer.update()
        n_before = len(bpy.data.objects)
        res = preview.build_preview(bpy.context, [root], 0,
                                    dict(count=4, seed=1, page=0, spacing=0.0))
        copies = [o for o in bpy.data.objects if o.get(preview.TAG) and o.type == 'MESH']
        self.assertEqual(len(copies), 4 * 7)
        parts = ["Back", "Badge", "Leg0", "Leg1", "Leg2", "Leg3", "Seat"]
        for row in res["rows"]:
            chosen = {s.name: m.ref for s, pos, m in row["choices"]["Chair"] if s.dummy}
            self.assertEqual(sorted(chosen), ["frame", "seat"])
            dups = {p: bpy.data.objects["Chair #%d %s" % (row["index"], p)] for p in parts}
            offset = None
            for p, dup in dups.items():
                orig = bpy.data.objects[p]
                self.assertIs(dup.data, orig.data)
                d = _np(dup.matrix_world) - _np(orig.matrix_world)
                self.assertLess(float(np.abs(d[:3, :3]).max()), 1e-6, p)  # same rotation
                offset = d[:3, 3] if offset is None else offset
                np.testing.assert_allclose(d[:3, 3], offset, atol=1e-5)   # moved together
            seat = dups["Seat"].material_slots
            self.assertEqual([(s.link, s.material) for s in seat],
                             [('OBJECT', chosen["seat"]), ('OBJECT', chosen["frame"])])
            for leg in ("Leg0", "Leg1", "Leg2", "Leg3"):
                self.assertEqual(dups[leg].material_slots[0].material, chosen["frame"])
            self.assertEqual(dups["Back"].material_slots[0].link, 'DATA')     # fixed paint
            self.assertEqual(dups["Badge"].material_slots[1].material, chosen["seat"])
        preview.remove_preview()
        self.assertEqual(len(bpy.data.objects), n_before)
        # the render preview's framing covers every exported vertex
        db = os.path.join(self.tmp, "db")
        self.export(db)
        got = exported(db, "chair")[0].reshape(-1, 3)
        centre, radius = native_preview._bounds(root)
        self.assertLessEqual(float(np.linalg.norm(got - np.array(centre), axis=1).max()),
                             radius + 1e-6)


class TestImports(ModelTest):
    """Models imported from files the test writes with Blender's own exporters."""

    @classmethod
    def setUpClass(cls):
        cls.files, cls._rm_files = work_dir("model_files")
        build_chair()
        bpy.context.view_layer.update()
        root = bpy.data.objects["Chair"]
        tris, names = blender_soup(root)
        cls.source = (tris, [base_name(n) for n in names])
        cls.height = float(np.ptp(tris.reshape(-1, 3)[:, 2]))
        bpy.ops.export_scene.gltf(filepath=os.path.join(cls.files, "chair.glb"),
                                  export_format='GLB')
        bpy.ops.wm.obj_export(filepath=os.path.join(cls.files, "chair.obj"))
        bpy.ops.wm.collada_export(filepath=os.path.join(cls.files, "chair.dae"))

    @classmethod
    def tearDownClass(cls):
        if cls._rm_files:
            shutil.rmtree(cls.files, ignore_errors=True)

    def imported(self, name):
        reset()
        new = importers.import_file(os.path.join(self.files, name))
        self.assertTrue(new)
        bpy.context.view_layer.update()
        return new

    def export_root(self, root):
        root.synthpipe.export = True
        root.synthpipe.semantic_class = "chair"
        finish_roles(self)
        bpy.context.view_layer.update()
        probs = validate.problems(bpy.context.scene)
        self.assertEqual(validate.errors(probs), [], probs)
        db = os.path.join(self.tmp, "db")
        self.export(db)
        return db

    def test_gltf_hierarchy(self):
        new = self.imported("chair.glb")
        root = bpy.data.objects["Chair"]
        self.assertEqual(root.type, 'EMPTY')
        legs = [o for o in new if o.name.startswith("Leg")]
        self.assertEqual(len(legs), 4)
        self.assertEqual(len({o.data.name for o in legs}), 1)   # instanced: one mesh
        self.assertIsNot(np.__dict__.get("bool"), bool)   # the alias is gone again
        db = self.export_root(root)
        got = self.check_model(db, root, "chair", self.source)
        self.assertAlmostEqual(float(np.ptp(got.reshape(-1, 3)[:, 2])), self.height, delta=1e-4)
        self.check_render(db, "chair", got)

    def test_collada_hierarchy(self):
        new = self.imported("chair.dae")
        root = bpy.data.objects["Chair"]
        self.assertEqual(len([o for o in new if o.type == 'MESH']), 7)
        db = self.export_root(root)
        got = self.check_model(db, root, "chair", self.source)
        self.assertAlmostEqual(float(np.ptp(got.reshape(-1, 3)[:, 2])), self.height, delta=1e-4)
        self.check_render(db, "chair", got)

    def test_obj_as_collection_instance(self):
        """OBJ has no hierarchy: the importer makes seven objects, each turned 90° about X
        (its Y-up to Z-up conversion, left unapplied on the objects).  In a collection,
        instanced by an empty, they are one model, upright."""
        new = self.imported("chair.obj")
        self.assertEqual(len(new), 7)
        for o in new:
            self.assertAlmostEqual(o.rotation_euler.x, math.pi / 2, places=5)
        coll = bpy.data.collections.new("Chair parts")
        bpy.context.scene.collection.children.link(coll)
        for o in new:
            for c in list(o.users_collection):
                c.objects.unlink(o)
            coll.objects.link(o)
        bpy.context.view_layer.layer_collection.children[coll.name].exclude = True
        root = link(bpy.data.objects.new("Chair", None))
        root.instance_type = 'COLLECTION'
        root.instance_collection = coll
        db = self.export_root(root)
        got = self.check_model(db, root, "chair", self.source)
        self.assertAlmostEqual(float(np.ptp(got.reshape(-1, 3)[:, 2])), self.height, delta=1e-4)
        self.check_render(db, "chair", got)

    def test_prepare_obj_import(self):
        """Prepare Model on an OBJ import: one model under a new empty, rotations applied,
        origin at the bottom centre, upright, marked for export; then exported and rendered."""
        new = self.imported("chair.obj")
        for o in new:
            o.select_set(True)
        bpy.context.view_layer.objects.active = new[0]
        self.assertIn('UNDO', prepare.SYNTHPIPE_OT_prepare_model.bl_options)
        self.assertEqual(bpy.ops.synthpipe.prepare_model(), {'FINISHED'})
        root = bpy.context.view_layer.objects.active
        self.assertEqual(root.type, 'EMPTY')
        self.assertEqual(sorted(c.name for c in root.children), sorted(o.name for o in new))
        self.assertTrue(root.synthpipe.export)
        for o in new:   # applied: no rotation left, the data is upright
            self.assertLess(max(abs(a) for a in o.matrix_world.to_euler()), 1e-6, o.name)
            self.assertAlmostEqual(max(abs(s - 1) for s in o.matrix_world.to_scale()), 0.0,
                                   places=6)
        dg = bpy.context.evaluated_depsgraph_get()
        lo, hi = models.vertex_bounds(root, dg)
        origin = np.array(root.matrix_world.translation)
        np.testing.assert_allclose(origin, [(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, lo[2]],
                                   atol=1e-6)
        self.assertAlmostEqual(hi[2] - lo[2], self.height, delta=1e-4)
        self.assertEqual(root.name, "Model")   # the imported objects' collection: the scene's
        db = self.export_root(root)
        got = self.check_model(db, root, "model", self.source)
        self.assertAlmostEqual(float(got.reshape(-1, 3)[:, 2].min()), 0.0, delta=1e-6)
        self.check_render(db, "model", got)


class TestPrepare(ModelTest):
    def lying_person(self):
        """A standing figure (torso and head, 1.8 m) exported to OBJ and imported without the
        axis conversion: Y-up data, no rotation on the objects (lying on its back)."""
        reset()
        m = plain_material("skin", (0.8, 0.6, 0.5))
        torso = link(bpy.data.objects.new("Torso", cube_mesh("TorsoM", (0.5, 0.3, 1.55), [m])))
        torso.location = (0, 0, 1.55 / 2)
        head = link(bpy.data.objects.new("Head", cube_mesh("HeadM", (0.2, 0.22, 0.25), [m])))
        head.location = (0, 0, 1.55 + 0.125)
        path = os.path.join(self.tmp, "person.obj")
        bpy.ops.wm.obj_export(filepath=path)
        reset()
        bpy.ops.wm.obj_import(filepath=path, forward_axis='Y', up_axis='Z')
        new = sorted(bpy.data.objects, key=lambda o: o.name)
        for o in new:
            self.assertLess(abs(o.rotation_euler.x), 1e-6)
        return new

    def test_up_axis_and_size_warnings(self):
        new = self.lying_person()
        roots, log = prepare.prepare_model(bpy.context, new, semantic_class="person")
        root = roots[0]
        text = "\n".join(log)
        self.assertIn("may lie on its side", text)
        self.assertIn("Up axis Y", text)
        dg = bpy.context.evaluated_depsgraph_get()
        lo, hi = models.vertex_bounds(root, dg)
        self.assertAlmostEqual(hi[2] - lo[2], 0.3, delta=1e-5)    # lying: its depth is up
        probs = [p for p in validate.problems(bpy.context.scene) if p.code == 'SIZE']
        self.assertEqual(len(probs), 1, probs)
        self.assertIn("lie on its side", probs[0].message)
        self.assertIn("a person is typically 1-2.1 m tall", probs[0].message)
        # Up axis Y turns it upright: no warning any more
        roots, log = prepare.prepare_model(bpy.context, [root], up='Y')
        self.assertIn("turned +Y up to +Z", "\n".join(log))
        self.assertNotIn("warning", "\n".join(log))
        lo2, hi2 = models.vertex_bounds(root, bpy.context.evaluated_depsgraph_get())
        self.assertAlmostEqual(hi2[2] - lo2[2], 1.8, delta=1e-5)
        # the head is on top
        head = next(o for o in bpy.data.objects if o.name.startswith("Head"))
        hlo, hhi = models.vertex_bounds(head, bpy.context.evaluated_depsgraph_get())
        self.assertAlmostEqual(hhi[2], hi2[2], delta=1e-5)
        np.testing.assert_allclose(np.array(root.matrix_world.translation),
                                   [(lo2[0] + hi2[0]) / 2, (lo2[1] + hi2[1]) / 2, lo2[2]],
                                   atol=1e-6)
        self.assertEqual([p for p in validate.problems(bpy.context.scene) if p.code == 'SIZE'],
                         [])

    def test_size_warnings_units(self):
        for scale, word in ((100.0, "tall"), (0.001, "tall")):
            reset()
            build_chair()
            root = bpy.data.objects["Chair"]
            root.scale = (scale,) * 3
            root.synthpipe.export = True
            root.synthpipe.semantic_class = "chair"
            bpy.context.view_layer.update()
            probs = [p for p in validate.problems(bpy.context.scene) if p.code == 'SIZE']
            self.assertEqual(len(probs), 1, (scale, probs))
            self.assertIn("check the scale", probs[0].message)
            self.assertIn("a chair is typically", probs[0].message)
            _, log = prepare.prepare_model(bpy.context, [root])
            self.assertTrue(any("warning" in l and "check the scale" in l for l in log), log)
        # a class of the scene with a height of its own, and an unknown class
        c = bpy.context.scene.synthpipe.classes.add()
        c.name, c.class_id, c.size = "gizmo", 5, 2.0
        root.synthpipe.semantic_class = "gizmo"
        probs = [p for p in validate.problems(bpy.context.scene) if p.code == 'SIZE']
        self.assertIn("the class's size 2 m", probs[0].message)
        root.synthpipe.semantic_class = "unknown_thing"
        probs = [p for p in validate.problems(bpy.context.scene) if p.code == 'SIZE']
        self.assertIn("large: check the scale", probs[0].message)   # 1.5 mm: generic check

    def test_mirrored_part_applied(self):
        """Applying a negative scale flips the faces: the export is the same before and after
        Prepare Model."""
        build_chair()
        root = bpy.data.objects["Chair"]
        seat = bpy.data.objects["Seat"]
        seat.scale = (-0.45, 0.42, 0.05)
        seat.data.vertices[0].co.x -= 0.2
        bpy.context.view_layer.update()
        finish_roles(self)
        root.synthpipe.export = True
        root.synthpipe.semantic_class = "chair"
        before = blender_soup(root)
        roots, log = prepare.prepare_model(bpy.context, [root], origin='KEEP')
        self.assertIn("Seat: applied", "\n".join(log))
        self.assertIn("Leg0, Leg1, Leg2, Leg3: kept their transforms", "\n".join(log))
        self.assertTrue(models.is_identity(np.round(_np(seat.matrix_world) -
                                                    _np(Matrix.Translation(
                                                        seat.matrix_world.translation)),
                                                    12) + np.eye(4)))
        db = os.path.join(self.tmp, "db")
        self.export(db)
        got = self.check_model(db, root, "chair")
        match_soups(self, got, [None] * len(got), before[0], [None] * len(got), 2e-5)

    def test_cli_prepare_then_export(self):
        build_chair()
        obj = os.path.join(self.tmp, "chair.obj")
        bpy.ops.wm.obj_export(filepath=obj)
        glb = os.path.join(self.tmp, "chair.glb")
        bpy.ops.export_scene.gltf(filepath=glb, export_format='GLB')
        out = os.path.join(self.tmp, "prepared.blend")
        cmd = [bpy.app.binary_path, "-b", "--factory-startup", "--python-exit-code", "1",
               "-P", CLI_SCRIPT, "--", "prepare", "--import", obj, "--import", glb,
               "--class", "chair", "--save", out]
        r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                           timeout=300)
        self.assertEqual(r.returncode, 0, r.stdout)
        self.assertIn("applied rotation X 90", r.stdout)
        self.assertIn("marked Export as model", r.stdout)
        bpy.ops.wm.open_mainfile(filepath=out)
        roots = [o for o in bpy.data.objects if o.synthpipe.export]
        self.assertEqual(len(roots), 2)
        for root in roots:
            self.assertEqual(root.synthpipe.semantic_class, "chair")
            lo, hi = models.vertex_bounds(root, bpy.context.evaluated_depsgraph_get())
            self.assertAlmostEqual(lo[2], root.matrix_world.translation.z, places=5)
        # the prepared file exports as it is (the imported materials: fixed slots)
        db = os.path.join(self.tmp, "db")
        r = subprocess.run([bpy.app.binary_path, "-b", "--factory-startup", out,
                            "--python-exit-code", "1", "-P", CLI_SCRIPT, "--", "export",
                            "--db", db] + (["--check", CLI] if CLI else ["--no-check"]),
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                           timeout=300)
        self.assertEqual(r.returncode, 0, r.stdout)
        self.assertIn("2 models", r.stdout)
        # --object on a saved file: the origin to the centre this time
        r = subprocess.run([bpy.app.binary_path, "-b", "--factory-startup", out,
                            "--python-exit-code", "1", "-P", CLI_SCRIPT, "--", "prepare",
                            "--object", "Chair", "--origin", "center", "--save", out],
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                           timeout=300)
        self.assertEqual(r.returncode, 0, r.stdout)
        self.assertIn("Chair: origin moved to the centre", r.stdout)
        bpy.ops.wm.open_mainfile(filepath=out)
        root = bpy.data.objects["Chair"]
        lo, hi = models.vertex_bounds(root, bpy.context.evaluated_depsgraph_get())
        np.testing.assert_allclose(np.array(root.matrix_world.translation), (lo + hi) / 2,
                                   atol=1e-5)
        r = subprocess.run(cmd[:cmd.index("--") + 1] + ["prepare", "--import",
                                                        "/nonexistent.glb"],
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                           timeout=300)
        self.assertEqual(r.returncode, 2, r.stdout)
        self.assertIn("no such file", r.stdout)


class TestUVs(ModelTest):
    def textured(self, name="Oak texture", tags=("wood",)):
        m = plain_material(name, (1, 1, 1))
        tree = m.node_tree
        img = tree.nodes.new("ShaderNodeTexImage")
        img.name = "Grain"
        img.image = bpy.data.images.load(ALBEDO)
        tree.links.new(img.outputs["Color"], tree.nodes["Principled BSDF"].inputs["Base Color"])
        if tags:
            m.synthpipe.universal = True
            for t in tags:
                m.synthpipe.tags.add().name = t
        m.use_fake_user = True
        return m

    def test_texture_without_uvs_is_an_error(self):
        reset()
        tex = self.textured()
        me = cube_mesh("Plain", (1, 1, 1), [tex])
        while me.uv_layers:
            me.uv_layers.remove(me.uv_layers[0])
        o = link(bpy.data.objects.new("Crate", me))
        o.synthpipe.export = True
        o.synthpipe.semantic_class = "crate"
        errs = [p for p in validate.errors(validate.problems(bpy.context.scene))
                if p.code == 'NEEDS_UV']
        self.assertEqual(len(errs), 1)
        self.assertEqual(str(errs[0]), "object 'Crate': the mesh has no UV map but material "
                         "'Oak texture' (Image Texture 'Grain') needs UVs: add a UV map "
                         "(UV > Unwrap or Smart UV Project)")
        db = os.path.join(self.tmp, "db")
        with self.assertRaises(export.ExportError) as cm:
            self.export(db, check=False)
        self.assertIn("object 'Crate'", cm.exception.details())
        self.assertIn("no UV map", cm.exception.details())
        # a dummy slot whose candidate is textured: the same, naming the slot
        d = bpy.data.materials.new("woody")
        d.synthpipe.role = 'DUMMY'
        d.synthpipe.dummy_tags.add().name = "wood"
        me.materials[0] = d
        errs = [p for p in validate.problems(bpy.context.scene) if p.code == 'NEEDS_UV']
        self.assertIn("slot 'woody' may get material 'Oak texture'", errs[0].message)
        # a modifier: only the evaluation can tell, the export finds it (a part of a model)
        me.materials[0] = tex
        o.synthpipe.export = False
        root = link(bpy.data.objects.new("Pallet", None))
        root.synthpipe.export = True
        root.synthpipe.semantic_class = "crate"
        o.parent = root
        o.modifiers.new("Bevel", 'BEVEL')
        self.assertEqual([p for p in validate.problems(bpy.context.scene)
                          if p.code == 'NEEDS_UV'], [])
        with self.assertRaises(export.ExportError) as cm:
            self.export(db, check=False)
        self.assertIn("object 'Pallet': part 'Crate' has no UV map but material 'Oak texture'",
                      cm.exception.details())
        # with UVs it exports
        me.uv_layers.new(name="UVMap")
        self.export(db)

    def test_uv_need_from_the_node_tree(self):
        reset()
        m = plain_material("Procedural", (1, 1, 1))
        tree = m.node_tree
        noise = tree.nodes.new("ShaderNodeTexNoise")      # Generated coordinates: no UVs
        tree.links.new(noise.outputs["Color"], tree.nodes["Principled BSDF"].inputs["Base Color"])
        self.assertEqual(models.material_uv_users(m), [])
        tc = tree.nodes.new("ShaderNodeTexCoord")
        tree.links.new(tc.outputs["UV"], noise.inputs["Vector"])
        self.assertEqual(models.material_uv_users(m), ["Texture Coordinate 'Texture Coordinate' "
                                                       "(UV)"])
        tree.links.new(tc.outputs["Object"], noise.inputs["Vector"])
        self.assertEqual(models.material_uv_users(m), [])
        nmap = tree.nodes.new("ShaderNodeNormalMap")
        tree.links.new(nmap.outputs["Normal"], tree.nodes["Principled BSDF"].inputs["Normal"])
        self.assertEqual(models.material_uv_users(m), ["Normal Map 'Normal Map' (tangent space)"])
        nmap.space = 'OBJECT'
        self.assertEqual(models.material_uv_users(m), [])


class TestGltfImporter(ModelTest):
    def test_standard_importer_works_and_numpy_is_restored(self):
        build_chair()
        path = os.path.join(self.tmp, "chair.glb")
        bpy.ops.export_scene.gltf(filepath=path, export_format='GLB')
        needed = importers.numpy_needs_bool_alias()
        cls = bpy.types.IMPORT_SCENE_OT_gltf
        self.assertIsNotNone(getattr(cls.execute, "_synthpipe_original", None))
        for how in ("menu", "synthpipe"):
            reset()
            if how == "menu":
                r = bpy.ops.import_scene.gltf(filepath=path)
            else:
                r = bpy.ops.synthpipe.import_gltf(filepath=path, prepare=True)
            self.assertEqual(r, {'FINISHED'})
            self.assertEqual(len([o for o in bpy.data.objects if o.type == 'MESH']), 7, how)
            self.assertEqual(importers.numpy_needs_bool_alias(), needed)   # numpy as before
            if needed:
                self.assertNotIn("bool", np.__dict__)
        self.assertTrue(bpy.data.objects["Chair"].synthpipe.export)   # prepared
        # without the add-on the wrapper is gone (and the importer fails again on numpy 1.24)
        synthpipe.unregister()
        try:
            self.assertIsNone(getattr(cls.execute, "_synthpipe_original", None))
            if needed:
                reset()
                with self.assertRaises(RuntimeError) as cm:
                    bpy.ops.import_scene.gltf(filepath=path)
                self.assertIn("has no attribute 'bool'", str(cm.exception))
                self.assertNotIn("bool", np.__dict__)
        finally:
            synthpipe.register()
        self.assertIsNotNone(getattr(cls.execute, "_synthpipe_original", None))

    def test_alias_restored_after_an_error(self):
        needed = importers.numpy_needs_bool_alias()
        with self.assertRaises(RuntimeError):
            with importers.numpy_bool_alias() as added:
                self.assertEqual(added, needed)
                if needed:
                    self.assertIs(np.__dict__["bool"], bool)
                raise RuntimeError("inside")
        self.assertEqual(importers.numpy_needs_bool_alias(), needed)
        with self.assertRaises(RuntimeError) as cm:
            importers.import_file(os.path.join(self.tmp, "missing.glb"))
        self.assertIn("no such file", str(cm.exception))


if __name__ == "__main__":
    unittest.main()
