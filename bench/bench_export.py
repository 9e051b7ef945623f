# SPDX-License-Identifier: GPL-3.0-or-later
"""Export time of the Blender add-on (addon/export.py), headless.

    blender -b --factory-startup --python-exit-code 1 -P bench/bench_export.py -- \
        [--synthpipe build/synthpipe] [--quick] [--work DIR]

(bench/bench_export.sh runs exactly this.)  Two files, each exported into a
fresh folder and then again into the same folder:

1. the bundled database: the Blender file scripts/gen_materials_db.py builds
   (28 materials, 15 models, 8 HDRIs);
2. a synthetic file: 100 materials (Principled BSDF constants, every tenth
   with a 512 x 512 image texture) and 20 models of 100 000 triangles each
   (a displaced grid of 50 000 quads with UVs and 3 dummy slots), 20 distinct
   meshes; --quick: 5 models.

Printed per export: the wall time of export_database() without the
`synthpipe check` run, the CPU time of Blender's process (all its threads;
the check runs in a child process and is not counted), the check's time
apart (when --synthpipe is given or found), and the breakdown of the wall time: problems (read_db / collect /
find_problems), meshes (meshio.mesh_arrays: evaluation, triangulation, vertex
splitting), .spm bytes (meshio.spm_bytes), materials (material XML, texture
planning), comparison with the old tree, writing the files.  Goal: the
synthetic export under 10 s on the 2-core test machine.  A benchmark, never
a test: it prints figures and exits 0.
"""

import argparse
import importlib.util
import math
import os
import shutil
import sys
import tempfile
import time

import bpy
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)


def load_module(name, path):
    spec = importlib.util.spec_from_file_location(name, path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


GEN = load_module("gen_materials_db", os.path.join(ROOT, "scripts", "gen_materials_db.py"))


class Timers:
    """Wall time spent in wrapped functions (exclusive of nothing: nested calls add up)."""

    def __init__(self):
        self.t = {}
        self._undo = []

    def wrap(self, module, attr, label):
        fn = getattr(module, attr)

        def timed(*a, **k):
            t0 = time.perf_counter()
            try:
                return fn(*a, **k)
            finally:
                self.t[label] = self.t.get(label, 0.0) + time.perf_counter() - t0

        setattr(module, attr, timed)
        self._undo.append((module, attr, fn))

    def restore(self):
        for module, attr, fn in reversed(self._undo):
            setattr(module, attr, fn)
        self._undo = []


def timed_export(addon, scene, out, cli):
    ex, val, mio = addon.export, addon.validate, addon.meshio
    tm = Timers()
    tm.wrap(val, "read_db", "problems")
    tm.wrap(val, "collect", "problems")
    tm.wrap(val, "find_problems", "problems")
    tm.wrap(ex, "_depsgraph", "depsgraph")
    tm.wrap(mio, "mesh_arrays", "meshes")
    tm.wrap(mio, "spm_bytes", "spm bytes")
    tm.wrap(ex, "material_xml", "materials")
    tm.wrap(ex, "_same_bytes", "compare")
    tm.wrap(ex, "_place", "write")
    tm.wrap(ex, "run_check", "check")
    t0 = time.perf_counter()
    c0 = time.process_time()
    try:
        result = ex.export_database(scene, out, cli=cli, check=cli is not None,
                                    allow_unsupported=False, log=lambda *a: None)
    except ex.ExportError as exc:
        raise SystemExit("bench_export: " + exc.details())
    finally:
        tm.restore()
    total = time.perf_counter() - t0
    tm.t["cpu"] = time.process_time() - c0
    return result, total, tm.t


def report(label, result, total, t):
    check = t.get("check", 0.0)
    print("%-32s %6.2f s export (cpu %.2f s; + %.2f s synthpipe check)  %s" % (
        label, total - check, t["cpu"], check,
        "up to date" if result.up_to_date else "%d written, %d unchanged" % (
            len(result.written), len(result.unchanged))))
    parts = ["%s %.2f" % (k, t[k]) for k in ("problems", "depsgraph", "meshes", "spm bytes",
                                             "materials", "compare", "write") if k in t]
    other = total - check - sum(t.get(k, 0.0) for k in (
        "problems", "depsgraph", "meshes", "spm bytes", "materials", "compare", "write"))
    parts.append("other %.2f" % other)
    print("%-32s        wall time (s): %s" % ("", ", ".join(parts)))


# --------------------------------------------------------------------------- synthetic file


def grid_mesh(name, n, seed):
    """A displaced n x n grid of quads (2 n^2 triangles), UVs, 3 material bands."""
    me = bpy.data.meshes.new(name)
    k = n + 1
    ii, jj = np.meshgrid(np.arange(k, dtype=np.float32), np.arange(k, dtype=np.float32),
                         indexing="ij")
    x = ii / n - 0.5
    y = jj / n - 0.5
    z = 0.03 * np.sin(2 * math.pi * (3 + seed % 5) * x) * np.cos(2 * math.pi * 4 * y)
    co = np.stack([x, y, z], axis=-1).reshape(-1, 3).astype(np.float32)
    a = (np.arange(n)[:, None] * k + np.arange(n)[None, :]).ravel()
    quads = np.stack([a, a + k, a + k + 1, a + 1], axis=-1).astype(np.int32)
    me.vertices.add(len(co))
    me.vertices.foreach_set("co", co.ravel())
    me.loops.add(quads.size)
    me.loops.foreach_set("vertex_index", quads.ravel())
    me.polygons.add(len(quads))
    me.polygons.foreach_set("loop_start", np.arange(0, quads.size, 4, dtype=np.int32))
    me.polygons.foreach_set("loop_total", np.full(len(quads), 4, dtype=np.int32))
    band = (np.arange(len(quads)) // n * 3 // n).astype(np.int32)
    me.polygons.foreach_set("material_index", band)
    me.polygons.foreach_set("use_smooth", np.ones(len(quads), dtype=bool))
    uv = me.uv_layers.new(name="UVMap")
    uv.data.foreach_set("uv", co[quads.ravel(), :2].ravel() + 0.5)
    me.update()
    me.validate()
    return me


def build_synthetic(models, texdir):
    GEN.clear_file()
    scene = bpy.context.scene
    tags = ["wood", "metal", "plastic", "fabric", "stone"]
    for i in range(100):
        m = bpy.data.materials.new("Material %03d" % i)
        m.use_nodes = True
        m.use_fake_user = True
        bsdf = m.node_tree.nodes["Principled BSDF"]
        bsdf.inputs["Base Color"].default_value = ((i % 7) / 7, (i % 11) / 11, (i % 13) / 13, 1)
        bsdf.inputs["Roughness"].default_value = (i % 10) / 10
        if i % 10 == 0:
            img = bpy.data.images.new("tex_%03d" % i, 512, 512)
            px = np.random.default_rng(i).random((512, 512, 4), dtype=np.float32)
            px[..., 3] = 1
            img.pixels.foreach_set(px.ravel())
            img.filepath_raw = os.path.join(texdir, "tex_%03d.png" % i)
            img.file_format = 'PNG'
            img.save()
            node = m.node_tree.nodes.new("ShaderNodeTexImage")
            node.image = img
            m.node_tree.links.new(node.outputs["Color"], bsdf.inputs["Base Color"])
        s = m.synthpipe
        s.universal = True
        s.tags.add().name = tags[i % len(tags)]
    dummies = []
    for j, t in enumerate(("wood metal", "plastic fabric", "stone")):
        d = GEN.make_dummy("part_%d" % j, "tags", t)
        dummies.append(d)
    n = 224  # 2 * 224^2 = 100 352 triangles
    for i in range(models):
        me = grid_mesh("grid_%02d" % i, n, i)
        for d in dummies:
            me.materials.append(d)
        ob = bpy.data.objects.new("model_%02d" % i, me)
        scene.collection.objects.link(ob)
        ob.synthpipe.export = True
        ob.synthpipe.semantic_class = "thing"
    scene.synthpipe.classes.clear()
    c = scene.synthpipe.classes.add()
    c.name = "thing"
    c.class_id = 1
    return scene, 2 * n * n


def main(argv):
    ap = argparse.ArgumentParser(prog="blender -b -P bench/bench_export.py --")
    ap.add_argument("--synthpipe", help="the synthpipe program for the check (default: "
                    "$SYNTHPIPE_CLI, synthpipe on PATH, build/synthpipe)")
    ap.add_argument("--quick", action="store_true", help="5 synthetic models instead of 20")
    ap.add_argument("--work", help="folder for the exports (default: a temporary one, removed)")
    args = ap.parse_args(argv)
    addon = GEN.load_addon()
    cli = GEN.find_cli(args.synthpipe)
    work = args.work or tempfile.mkdtemp(prefix="sp-bench-export-")
    os.makedirs(work, exist_ok=True)
    texdir = tempfile.mkdtemp(prefix="sp-bench-tex-")
    print("bench_export: Blender %s, add-on from %s, check: %s" % (
        bpy.app.version_string, os.path.join(ROOT, "addon"), cli or "none"))
    try:
        t0 = time.perf_counter()
        scene, _ = GEN.build_file(texdir)
        print("bundled database: file built in %.2f s (not counted)" % (time.perf_counter() - t0))
        out = os.path.join(work, "bundled")
        shutil.rmtree(out, ignore_errors=True)
        for label in ("bundled, fresh folder", "bundled, again (unchanged)"):
            r, total, t = timed_export(addon, scene, out, cli)
            report(label, r, total, t)

        models = 5 if args.quick else 20
        t0 = time.perf_counter()
        scene, tris = build_synthetic(models, texdir)
        print("synthetic: 100 materials (10 textured), %d models x %d triangles; built in %.2f s "
              "(not counted)" % (models, tris, time.perf_counter() - t0))
        out = os.path.join(work, "synthetic")
        shutil.rmtree(out, ignore_errors=True)
        for label in ("synthetic, fresh folder", "synthetic, again (unchanged)"):
            r, total, t = timed_export(addon, scene, out, cli)
            report(label, r, total, t)
        bpy.data.materials["Material 050"].node_tree.nodes["Principled BSDF"] \
            .inputs["Roughness"].default_value = 0.77
        r, total, t = timed_export(addon, scene, out, cli)
        report("synthetic, one material changed", r, total, t)
        print("goal: synthetic export (fresh folder) under 10 s on the 2-core machine")
    finally:
        shutil.rmtree(texdir, ignore_errors=True)
        if not args.work:
            shutil.rmtree(work, ignore_errors=True)
    return 0


if __name__ == "__main__":
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    sys.exit(main(argv))
