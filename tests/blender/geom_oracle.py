# SPDX-License-Identifier: GPL-3.0-or-later
"""Blender as the oracle for the shader nodes that read the shading point (Geometry, Texture
Coordinate, Layer Weight, Fresnel, Light Path, Tangent, Object Info, UV Map, Attribute) and for
the vector nodes (Bump, Normal Map, Vector Transform): what Cycles 3.4 computes at every pixel
of a small scene.

    blender -b --factory-startup --python-exit-code 1 -P tests/blender/geom_oracle.py -- \
        --spec CASES.json --out VALUES.npz [--work DIR]

The texture and converter nodes take their inputs from face attributes (node_oracle.py); these
nodes take theirs from the surface, the object and the camera, so the oracle is a scene: three
objects with unapplied rotation and non-uniform scale (a smooth UV sphere, a flat-shaded cube,
a plane seen from its back), all triangulated, with Blender's UV maps, and a perspective camera.
Every case is a small node graph whose probed output goes to a Shader AOV; all cases are in one
material, so one render (1 sample, 0.01 px box filter, no bounces) gives every case at every
pixel.  What the C side needs to rebuild each pixel's shading point exactly comes with it: the
object and triangle a pixel sees (face attributes, exact), Cycles' barycentric coordinates
there (the Geometry node's Parametric output), and the geometry itself (corner positions,
normals and UVs of every triangle in object space, the object matrices, the camera).

CASES.json: {"cases": [{"id": "geo_normal",
                        "nodes": [{"id": "a", "type": "NewGeometry", "props": {},
                                   "inputs": {}}, ...],
                        "links": [["a.Position", "b.Vector"], ...],
                        "probe": "a.Normal"}, ...]}
Node types are format-graph.md's (bl_idname without "ShaderNode"); sockets by identifier or
"#N" (node_oracle.find_socket); an Image Texture node has "image": [path, colour space].

VALUES.npz: "case/<id>" (H*W, 3) float32 (a float output in all three columns), the pixel state
"px/obj" (H*W,) int32 (-1: background), "px/tri", "px/bary" (H*W, 2: Parametric x, y),
"px/position" (H*W, 3: Geometry Position); per object i "obj<i>/co", "obj<i>/no" (ntri, 3, 3;
corner normals: the vertex normals of a smooth face, zero for a flat one), "obj<i>/uv"
(ntri, 3, 2), "obj<i>/col" (ntri, 3, 4; the colour attribute "Col", FLOAT_COLOR on the
corners of the sphere and the plane; the cube has none), "obj<i>/matrix" (4, 4), "obj<i>/name"; "cam/matrix" (4, 4), "cam/params"
(lens mm, sensor width mm, width px, height px).
"""

import argparse
import json
import math
import os
import sys
import tempfile

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import node_oracle  # noqa: E402  (the EXR reader, the scene reset, socket lookup)

WIDTH, HEIGHT = 96, 72

# name, primitive, location, rotation (degrees, XYZ Euler), scale, smooth
OBJECTS = [
    ("Ball", "sphere", (0.0, 0.0, 0.1), (20.0, 10.0, 35.0), (1.0, 0.8, 1.2), True),
    ("Box", "cube", (1.7, 0.6, -0.1), (15.0, 30.0, 50.0), (0.5, 0.6, 0.7), False),
    ("Sheet", "plane", (-1.8, 0.4, 0.2), (-70.0, 10.0, 20.0), (0.9, 0.7, 1.0), True),
]
CAMERA = ((0.4, -6.0, 2.2), (0.0, 0.0, 0.05), 35.0)  # location, target, lens (mm)


def parse_args(argv):
    argv = argv[argv.index("--") + 1:] if "--" in argv else []
    ap = argparse.ArgumentParser(prog="geom_oracle.py")
    ap.add_argument("--spec", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--work", default=None)
    return ap.parse_args(argv)


def make_object(idx, name, prim, loc, rot, scale, smooth):
    if prim == "sphere":
        bpy.ops.mesh.primitive_uv_sphere_add(segments=24, ring_count=12, radius=1.0)
    elif prim == "cube":
        bpy.ops.mesh.primitive_cube_add(size=2.0)
    else:
        bpy.ops.mesh.primitive_plane_add(size=2.0)
    ob = bpy.context.active_object
    ob.name = name
    bpy.ops.object.mode_set(mode="EDIT")
    bpy.ops.mesh.select_all(action="SELECT")
    bpy.ops.mesh.quads_convert_to_tris(quad_method="FIXED", ngon_method="BEAUTY")
    bpy.ops.object.mode_set(mode="OBJECT")
    if smooth:
        bpy.ops.object.shade_smooth()
    else:
        bpy.ops.object.shade_flat()
    ob.location = loc
    ob.rotation_euler = tuple(math.radians(a) for a in rot)
    ob.scale = scale
    me = ob.data
    n = len(me.polygons)
    a = me.attributes.new("sp_obj", "FLOAT", "FACE")
    a.data.foreach_set("value", np.full(n, float(idx + 1), np.float32))
    a = me.attributes.new("sp_tri", "FLOAT", "FACE")
    a.data.foreach_set("value", np.arange(n, dtype=np.float32))
    if idx != 1:  # a colour attribute on the ball and the plane, none on the box
        rng = np.random.default_rng(11 + idx)
        a = me.attributes.new("Col", "FLOAT_COLOR", "CORNER")
        a.data.foreach_set("color", rng.uniform(0.0, 1.0, 4 * len(me.loops)).astype(np.float32))
    return ob


def export_object(ob):
    me = ob.data
    me.calc_loop_triangles()
    n = len(me.polygons)
    if len(me.loop_triangles) != n:
        raise node_oracle.OracleError("%s: not triangulated" % ob.name)
    co = np.empty((len(me.vertices), 3), np.float32)
    me.vertices.foreach_get("co", co.reshape(-1))
    vn = np.empty((len(me.vertices), 3), np.float32)
    me.vertices.foreach_get("normal", vn.reshape(-1))
    uvl = np.empty((len(me.loops), 2), np.float32)
    me.uv_layers["UVMap"].data.foreach_get("uv", uvl.reshape(-1))
    tri_v = np.empty((n, 3), np.int32)
    tri_l = np.empty((n, 3), np.int32)
    poly = np.empty(n, np.int32)
    me.loop_triangles.foreach_get("vertices", tri_v.reshape(-1))
    me.loop_triangles.foreach_get("loops", tri_l.reshape(-1))
    me.loop_triangles.foreach_get("polygon_index", poly)
    col = None
    if "Col" in me.attributes:
        lc = np.empty((len(me.loops), 4), np.float32)
        me.attributes["Col"].data.foreach_get("color", lc.reshape(-1))
        col = lc[tri_l]
    if not (poly == np.arange(n)).all():
        raise node_oracle.OracleError("%s: loop triangles not in face order" % ob.name)
    smooth = np.empty(n, bool)
    me.polygons.foreach_get("use_smooth", smooth)
    no = vn[tri_v] * smooth[:, None, None]
    m = np.array([list(r) for r in ob.matrix_world], np.float32)
    return co[tri_v], no.astype(np.float32), uvl[tri_l], m, col


def add_node(nt, spec, cid):
    try:
        node = nt.nodes.new("ShaderNode" + spec["type"])
    except RuntimeError as e:
        raise node_oracle.OracleError("case %s: node type %r: %s" % (cid, spec["type"], e))
    for k, v in spec.get("props", {}).items():
        if not hasattr(node, k):
            raise node_oracle.OracleError("case %s: %s has no property %r" % (cid, spec["type"], k))
        setattr(node, k, v)
    for k, v in spec.get("inputs", {}).items():
        node_oracle.find_socket(node.inputs, k, "input", cid).default_value = v
    if spec.get("image"):  # Image Texture: [path, Blender colour space]
        img = bpy.data.images.load(spec["image"][0], check_existing=False)
        img.colorspace_settings.name = spec["image"][1]
        node.image = img
    return node


def build_material(cases):
    mat = bpy.data.materials.new("sp_geom")
    mat.use_nodes = True
    nt = mat.node_tree
    nt.nodes.clear()
    out = nt.nodes.new("ShaderNodeOutputMaterial")
    emit = nt.nodes.new("ShaderNodeEmission")
    emit.inputs["Color"].default_value = (1, 1, 1, 1)
    nt.links.new(emit.outputs["Emission"], out.inputs["Surface"])

    def aov(sock, name, kind):
        a = nt.nodes.new("ShaderNodeOutputAOV")
        a.name = name
        nt.links.new(sock, a.inputs["Value" if kind == "VALUE" else "Color"])

    for nm in ("sp_obj", "sp_tri"):
        at = nt.nodes.new("ShaderNodeAttribute")
        at.attribute_type = "GEOMETRY"
        at.attribute_name = nm
        aov(at.outputs["Fac"], nm, "VALUE")
    geo = nt.nodes.new("ShaderNodeNewGeometry")
    aov(geo.outputs["Parametric"], "sp_bary", "COLOR")
    aov(geo.outputs["Position"], "sp_pos", "COLOR")

    aovs = [("sp_obj", "VALUE"), ("sp_tri", "VALUE"), ("sp_bary", "COLOR"), ("sp_pos", "COLOR")]
    for ci, c in enumerate(cases):
        cid = c["id"]
        nodes = {}
        for s in c["nodes"]:
            nodes[s["id"]] = add_node(nt, s, cid)
        for a, b in c.get("links", []):
            na, sa = a.split(".", 1)
            nb, sb = b.split(".", 1)
            nt.links.new(node_oracle.find_socket(nodes[na].outputs, sa, "output", cid),
                         node_oracle.find_socket(nodes[nb].inputs, sb, "input", cid))
        pn, ps = c["probe"].split(".", 1)
        sock = node_oracle.find_socket(nodes[pn].outputs, ps, "output", cid)
        kind = "VALUE" if sock.type in node_oracle.FLOAT_TYPES else "COLOR"
        name = "sp_c%d" % ci
        aov(sock, name, kind)
        aovs.append((name, kind))
    return mat, aovs


def run(args):
    with open(args.spec) as f:
        spec = json.load(f)
    cases = spec["cases"]
    ids = [c["id"] for c in cases]
    if len(set(ids)) != len(ids):
        raise node_oracle.OracleError("repeated case ids")
    scene = node_oracle.reset_scene()
    mat, aovs = build_material(cases)
    result = {}
    for i, (name, prim, loc, rot, scale, smooth) in enumerate(OBJECTS):
        ob = make_object(i, name, prim, loc, rot, scale, smooth)
        ob.data.materials.append(mat)
    bpy.context.view_layer.update()
    for i, (name, *_rest) in enumerate(OBJECTS):
        ob = bpy.data.objects[name]
        co, no, uv, m, col = export_object(ob)
        if col is not None:
            result["obj%d/col" % i] = col
        result["obj%d/co" % i] = co
        result["obj%d/no" % i] = no
        result["obj%d/uv" % i] = uv
        result["obj%d/matrix" % i] = m
        result["obj%d/name" % i] = np.array(name)

    loc, target, lens = CAMERA
    cam_data = bpy.data.cameras.new("sp_cam")
    cam_data.lens = lens
    cam_data.sensor_fit = "HORIZONTAL"
    cam_data.sensor_width = 36.0
    cam_data.clip_start = 1e-5  # Cycles measures Ray Length from the near clip plane
    cam = bpy.data.objects.new("sp_cam", cam_data)
    scene.collection.objects.link(cam)
    from mathutils import Vector
    d = Vector(target) - Vector(loc)
    cam.location = loc
    cam.rotation_euler = d.to_track_quat("-Z", "Y").to_euler()
    scene.camera = cam
    scene.render.resolution_x, scene.render.resolution_y = WIDTH, HEIGHT
    scene.render.resolution_percentage = 100
    bpy.context.view_layer.update()
    result["cam/matrix"] = np.array([list(r) for r in cam.matrix_world], np.float32)
    result["cam/params"] = np.array([lens, 36.0, WIDTH, HEIGHT], np.float64)

    vl = scene.view_layers[0]
    for name, kind in aovs:
        a = vl.aovs.add()
        a.name = name
        a.type = kind

    work = args.work or tempfile.mkdtemp(prefix="sp_geom_oracle_")
    os.makedirs(work, exist_ok=True)
    exr = os.path.join(work, "geom_oracle.exr")
    scene.render.image_settings.file_format = "OPEN_EXR_MULTILAYER"
    scene.render.image_settings.color_depth = "32"
    scene.render.image_settings.exr_codec = "NONE"
    scene.render.filepath = exr
    if args.work:
        bpy.ops.wm.save_as_mainfile(filepath=os.path.join(work, "geom_oracle.blend"))
    bpy.ops.render.render(write_still=True)
    chans = node_oracle.read_exr(exr)

    def flat(name, nc):
        return node_oracle.read_aov(chans, exr, name, nc).reshape(WIDTH * HEIGHT, nc)

    objid = np.rint(flat("sp_obj", 1)[:, 0]).astype(np.int32) - 1  # 0 where nothing is hit
    result["px/obj"] = objid
    result["px/tri"] = np.rint(flat("sp_tri", 1)[:, 0]).astype(np.int32)
    result["px/bary"] = flat("sp_bary", 3)[:, :2]
    result["px/position"] = flat("sp_pos", 3)
    for ci, c in enumerate(cases):
        name, kind = aovs[4 + ci]
        v = flat(name, 1 if kind == "VALUE" else 3)
        result["case/" + c["id"]] = np.repeat(v, 3, 1) if kind == "VALUE" else v
    tmp = args.out + ".tmp.npz"
    np.savez(tmp, **result)
    os.replace(tmp, args.out)
    print("geom_oracle: %d cases, %d of %d pixels on objects -> %s" % (
        len(cases), int((objid >= 0).sum()), WIDTH * HEIGHT, args.out))


def main():
    args = parse_args(sys.argv)
    try:
        run(args)
    except (node_oracle.OracleError, OSError, KeyError, ValueError) as e:
        print("geom_oracle: error: %s" % e, file=sys.stderr)
        sys.exit(1)


if __name__ == "__main__":
    main()
