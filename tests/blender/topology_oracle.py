# SPDX-License-Identifier: GPL-3.0-or-later
"""Blender's Geometry Pointiness and Random Per Island, baked by Cycles (tests/topology.py).

    blender -b --factory-startup --python-exit-code 1 -P tests/blender/topology_oracle.py -- \
        --work DIR

Builds test meshes in Blender 3.4 and writes, for each, DIR/NAME.spm and what Cycles gives at
every triangle corner: an Emission of (Pointiness, Random Per Island, 0) baked (type EMIT) into
a float colour attribute on the corners, written to DIR/oracle.json.

Meshes: a bumpy icosphere; two cubes and a bent grid in one mesh (three islands, a border);
a UV sphere with its seam.  Two kinds of case:
- "harness": the .spm holds the Blender mesh's own vertices; Cycles bakes the mesh that
  bench/cycles/scene_to_blender.py builds from that .spm (its build_mesh: the edges in the
  order the renderer joins them), so both values must agree exactly;
- "export": the .spm is the add-on's export of the mesh (vertices split at UV seams and sharp
  edges); Cycles bakes the original mesh.  Pointiness must agree (Cycles welds coincident
  vertices); Random Per Island is compared as a partition of the triangles into islands
  (the value hashes a root vertex index, which the export renumbers).
"""

import argparse
import json
import math
import os
import sys

import bmesh
import bpy
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(ROOT, "bench", "cycles"))
sys.path.insert(0, HERE)
import scene_to_blender  # noqa: E402
import run  # noqa: E402

meshio = run.load_addon().meshio


def triangulated(name, build):
    """A new mesh object made by build(bm), triangulated."""
    bm = bmesh.new()
    build(bm)
    bmesh.ops.triangulate(bm, faces=bm.faces[:])
    me = bpy.data.meshes.new(name)
    bm.to_mesh(me)
    bm.free()
    return me


def b_bumpy(bm):
    bmesh.ops.create_icosphere(bm, subdivisions=3, radius=1.0)
    for v in bm.verts:
        x, y, z = v.co
        v.co *= 1.0 + 0.2 * math.sin(5 * x) * math.cos(4 * y) + 0.1 * z * z


def b_cubes(bm):
    bmesh.ops.create_cube(bm, size=1.0)
    r = bmesh.ops.create_cube(bm, size=0.6)
    bmesh.ops.rotate(bm, verts=r["verts"], cent=(0, 0, 0),
                     matrix=__import__("mathutils").Matrix.Rotation(0.5, 3, 'Z'))
    bmesh.ops.translate(bm, verts=r["verts"], vec=(1.5, 0.2, 0.1))
    bmesh.ops.create_grid(bm, x_segments=6, y_segments=4, size=1.0)  # a flat grid: border
    for v in list(bm.verts)[-35:]:
        v.co.z += 0.3 * math.sin(3 * v.co.x) - 2.0


def b_uvsphere(bm):
    bm.loops.layers.uv.new("UVMap")
    bmesh.ops.create_uvsphere(bm, u_segments=24, v_segments=12, radius=0.8, calc_uvs=True)


def material():
    mat = bpy.data.materials.new("topology")
    mat.use_nodes = True
    nt = mat.node_tree
    nt.nodes.clear()
    geo = nt.nodes.new("ShaderNodeNewGeometry")
    comb = nt.nodes.new("ShaderNodeCombineXYZ")
    em = nt.nodes.new("ShaderNodeEmission")
    out = nt.nodes.new("ShaderNodeOutputMaterial")
    nt.links.new(geo.outputs["Pointiness"], comb.inputs["X"])
    nt.links.new(geo.outputs["Random Per Island"], comb.inputs["Y"])
    nt.links.new(comb.outputs["Vector"], em.inputs["Color"])
    em.inputs["Strength"].default_value = 1.0
    nt.links.new(em.outputs["Emission"], out.inputs["Surface"])
    return mat


def bake(ob, mat):
    """Cycles' values at every loop of ob's mesh: (loops, 2)."""
    me = ob.data
    me.materials.clear()
    me.materials.append(mat)
    attr = me.color_attributes.new("bake", 'FLOAT_COLOR', 'CORNER')
    me.color_attributes.active_color = attr
    for o in bpy.context.scene.objects:
        o.select_set(o == ob)
    bpy.context.view_layer.objects.active = ob
    bpy.ops.object.bake(type='EMIT', target='VERTEX_COLORS')
    col = np.empty(len(me.loops) * 4, np.float32)
    me.color_attributes["bake"].data.foreach_get("color", col)
    return col.reshape(-1, 4)[:, :2]


def corner_loops(me):
    """The loops of the loop triangles' corners, (T, 3): the .spm triangles' order."""
    me.calc_loop_triangles()
    tl = np.empty(len(me.loop_triangles) * 3, np.int32)
    me.loop_triangles.foreach_get("loops", tl)
    return tl.reshape(-1, 3)


def main(argv):
    ap = argparse.ArgumentParser()
    ap.add_argument("--work", required=True)
    a = ap.parse_args(argv)
    os.makedirs(a.work, exist_ok=True)
    bpy.ops.wm.read_homefile(use_empty=True)
    scene = bpy.context.scene
    scene.render.engine = 'CYCLES'
    scene.cycles.device = 'CPU'
    scene.cycles.samples = 1
    scene.render.bake.target = 'VERTEX_COLORS'
    mat = material()
    cases = []
    for name, build, kind in (("bumpy", b_bumpy, "harness"), ("cubes", b_cubes, "harness"),
                              ("bumpy_export", b_bumpy, "export"),
                              ("cubes_export", b_cubes, "export"),
                              ("uvsphere_export", b_uvsphere, "export")):
        me = triangulated(name, build)
        path = os.path.join(a.work, name + ".spm")
        if kind == "harness":
            co = np.empty(len(me.vertices) * 3, np.float32)
            me.vertices.foreach_get("co", co)
            tris = np.empty(len(me.polygons) * 3, np.int32)
            me.polygons.foreach_get("vertices", tris)
            with open(path, "wb") as f:
                f.write(meshio.spm_bytes(co.reshape(-1, 3), tris.reshape(-1, 3),
                                         np.zeros(len(me.polygons), np.uint16), 1))
            built = scene_to_blender.build_mesh(name + "_built",
                                                scene_to_blender.read_spm(path), 1)
            if len(built.polygons) != len(me.polygons):
                raise RuntimeError("%s: build_mesh dropped triangles" % name)
            ob = bpy.data.objects.new(name, built)
        else:
            # the UV sphere smooth (split at its UV seam only), the others flat (split at
            # every edge)
            for p in me.polygons:
                p.use_smooth = name.startswith("uvsphere")
            pos, nor, uvs, idx, slots = meshio.arrays_from_mesh(me, 1)
            if len(pos) <= len(me.vertices):
                raise RuntimeError("%s: the export did not split vertices" % name)
            with open(path, "wb") as f:
                f.write(meshio.spm_bytes(pos, idx, slots, 1, normals=nor, uvs=uvs))
            ob = bpy.data.objects.new(name, me)
        scene.collection.objects.link(ob)
        loops = corner_loops(ob.data)
        vals = bake(ob, mat)[loops]           # (T, 3, 2)
        cases.append({"name": name, "kind": kind, "spm": path,
                      "vertices": len(ob.data.vertices), "triangles": int(loops.shape[0]),
                      "pointiness": vals[:, :, 0].ravel().tolist(),
                      "random": vals[:, :, 1].ravel().tolist()})
        print("topology_oracle: %s (%s): %d triangles" % (name, kind, loops.shape[0]))
    with open(os.path.join(a.work, "oracle.json"), "w") as f:
        json.dump({"blender": bpy.app.version_string, "cases": cases}, f)
    return 0


if __name__ == "__main__":
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    sys.exit(main(argv))
