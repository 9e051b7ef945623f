# SPDX-License-Identifier: GPL-3.0-or-later
"""Blender as the oracle for shader node outputs: Cycles' value of a node's outputs at given points.

    blender -b --factory-startup --python-exit-code 1 -P tests/blender/node_oracle.py -- \
        --spec CASES.json --out VALUES.npz [--work DIR] [--width 256] [--cpu-kernel auto]

Given, per case, a node type, its props and constant inputs, which input sockets receive the test
point, and which outputs to read, it returns what Cycles 3.4 (SVM, CPU) computes at every point.
Used by the texture node tests (tests/tex_nodes.cmake) and meant for every node test of issue 10
(converters, colour nodes): nothing in it is specific to textures.

CASES.json:

    {
      "points": [[x, y, z, w], ...],          # default test points (w optional, 0)
      "cases": [
        {
          "id": "noise_3d_0",                 # unique; the key prefix in VALUES.npz
          "node": "ShaderNodeTexNoise",       # bl_idname of the node under test
          "props": {"noise_dimensions": "3D"},           # setattr(node, name, value)
          "inputs": {"Scale": 5.0, "Color1": [1, 0, 0, 1]},  # unlinked input defaults
          "bind": {"Vector": "xyz", "W": "w"},           # inputs fed with the point
          "outputs": ["Fac", "Color"],                   # outputs to read
          "points": [[...], ...],             # optional, instead of the default points
          "exec": "node.color_ramp.interpolation = 'EASE'"  # optional Python, `node` in scope
        }, ...
      ]
    }

Sockets (in "inputs", "bind", "outputs") are named by identifier (Blender 3.4's, e.g. "Scale",
"A_Float", "Result_Color") or by position as "#N" (for nodes whose sockets share a name, such
as Math's two "Value" inputs: "#0", "#1").  A bind value is "xyz" (the point's x, y, z as a
vector; a colour socket gets (x, y, z, 1) as Cycles converts a vector), or one of "x", "y",
"z", "w" (that float).  Outputs may be float, int, boolean, vector or colour sockets (not
shaders).

VALUES.npz (numpy, float32): for every case and output, "<id>/<output>" with shape (n,) for a
float output or (n, 3) for a vector / colour output (RGB: Cycles' AOVs drop the alpha), in the
order of the case's points; also "<id>/points" (n, 4), the points as given.

How: one mesh of pixel-sized quads, one quad per (case, point), seen by an orthographic camera
so that every pixel centre hits exactly one quad.  The point is a FACE-domain attribute of the
quad ("sp_pt" FLOAT_VECTOR, "sp_w" FLOAT) read by Attribute nodes: face attributes are not
interpolated, so Cycles sees the exact float32 values.  Each case is one material (its quads'
material index); the node's outputs go to Shader AOVs (slots "sp_val0.." for floats, "sp_col0.."
for vectors and colours), rendered with 1 sample, a 0.01 px box filter, no bounces, no
denoising, as an uncompressed float32 multilayer EXR, read back here.  A self-check AOV returns the point itself: the harness fails unless every pixel gives
back exactly the point it was given (so orientation, exactness and the pixel mapping are
tested on every run).  Exit status 1 (with a message) on any failure.
"""

import argparse
import json
import math
import os
import sys
import tempfile

import bpy
import numpy as np

FLOAT_TYPES = {"VALUE", "INT", "BOOLEAN"}
COLOR_TYPES = {"VECTOR", "RGBA"}


class OracleError(Exception):
    pass


def parse_args(argv):
    argv = argv[argv.index("--") + 1:] if "--" in argv else []
    ap = argparse.ArgumentParser(prog="node_oracle.py")
    ap.add_argument("--spec", required=True, help="the cases (JSON, see the module doc)")
    ap.add_argument("--out", required=True, help="the values Blender gives (.npz)")
    ap.add_argument("--work", default=None, help="keep the render and the .blend here")
    ap.add_argument("--width", type=int, default=256, help="image width in pixels")
    ap.add_argument("--cpu-kernel", choices=["auto", "avx2", "avx", "sse41", "sse3", "sse2"],
                    default="auto", help="restrict Cycles to this CPU kernel (Cycles' debug "
                    "flags; auto: the best the CPU has)")
    return ap.parse_args(argv)


def find_socket(sockets, name, what, case_id):
    if name.startswith("#"):
        i = int(name[1:])
        if not 0 <= i < len(sockets):
            raise OracleError("case %s: %s socket %s: the node has %d" % (case_id, what, name,
                                                                          len(sockets)))
        return sockets[i]
    for s in sockets:
        if s.identifier == name:
            return s
    for s in sockets:
        if s.name == name:
            return s
    raise OracleError("case %s: no %s socket %r (have %s)" % (
        case_id, what, name, ", ".join(s.identifier for s in sockets)))


def reset_scene(kernel="auto"):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    scene.render.engine = "CYCLES"
    cy = scene.cycles
    cy.device = "CPU"
    cy.samples = 1
    cy.use_adaptive_sampling = False
    cy.use_denoising = False
    cy.max_bounces = 0
    cy.diffuse_bounces = cy.glossy_bounces = cy.transmission_bounces = 0
    cy.volume_bounces = cy.transparent_max_bounces = 0
    cy.pixel_filter_type = "BOX"
    cy.filter_width = 0.01
    cy.seed = 0
    if kernel != "auto":
        order = ["sse2", "sse3", "sse41", "avx", "avx2"]
        for k in order:
            setattr(cy, "debug_use_cpu_" + k, order.index(k) <= order.index(kernel))
        # Cycles 3.4 reads its debug flags only with these two preferences on
        bpy.context.preferences.experimental.use_cycles_debug = True
        bpy.context.preferences.view.show_developer_ui = True
    scene.render.dither_intensity = 0.0
    scene.render.film_transparent = False
    scene.view_settings.view_transform = "Standard"
    scene.view_settings.look = "None"
    scene.render.use_compositing = False
    scene.render.use_sequencer = False
    scene.render.threads_mode = "FIXED"
    scene.render.threads = 2
    return scene


def build_mesh(points, width):
    """Quads of 1x1 at (c, -r - 1)..(c + 1, -r): one per point, row-major from the top."""
    n = len(points)
    k = np.arange(n)
    col = (k % width).astype(np.float32)
    row = (k // width).astype(np.float32)
    x0, y1 = col, -row
    x1, y0 = col + 1.0, -row - 1.0
    verts = np.empty((n, 4, 3), np.float32)
    verts[:, 0] = np.stack([x0, y0, np.zeros(n, np.float32)], 1)
    verts[:, 1] = np.stack([x1, y0, np.zeros(n, np.float32)], 1)
    verts[:, 2] = np.stack([x1, y1, np.zeros(n, np.float32)], 1)
    verts[:, 3] = np.stack([x0, y1, np.zeros(n, np.float32)], 1)
    me = bpy.data.meshes.new("sp_oracle")
    me.vertices.add(4 * n)
    me.vertices.foreach_set("co", verts.reshape(-1))
    me.loops.add(4 * n)
    me.loops.foreach_set("vertex_index", np.arange(4 * n, dtype=np.int32))
    me.polygons.add(n)
    me.polygons.foreach_set("loop_start", np.arange(0, 4 * n, 4, dtype=np.int32))
    me.polygons.foreach_set("loop_total", np.full(n, 4, np.int32))
    me.update(calc_edges=True)
    me.validate(verbose=False)
    if len(me.polygons) != n:
        raise OracleError("mesh has %d faces, expected %d" % (len(me.polygons), n))
    pts = np.asarray(points, np.float32)
    a = me.attributes.new("sp_pt", "FLOAT_VECTOR", "FACE")
    a.data.foreach_set("vector", np.ascontiguousarray(pts[:, :3]).reshape(-1))
    a = me.attributes.new("sp_w", "FLOAT", "FACE")
    a.data.foreach_set("value", np.ascontiguousarray(pts[:, 3]))
    return me


def build_material(case, nval, ncol, slot_of):
    """The case's material: attributes -> node under test -> AOV outputs."""
    cid = case["id"]
    mat = bpy.data.materials.new("sp_" + cid)
    mat.use_nodes = True
    nt = mat.node_tree
    nt.nodes.clear()
    out = nt.nodes.new("ShaderNodeOutputMaterial")
    emit = nt.nodes.new("ShaderNodeEmission")
    # not black: Cycles drops a shader without closures, and its AOV outputs with it
    emit.inputs["Color"].default_value = (1, 1, 1, 1)
    nt.links.new(emit.outputs["Emission"], out.inputs["Surface"])

    attr_pt = nt.nodes.new("ShaderNodeAttribute")
    attr_pt.attribute_type = "GEOMETRY"
    attr_pt.attribute_name = "sp_pt"
    attr_w = nt.nodes.new("ShaderNodeAttribute")
    attr_w.attribute_type = "GEOMETRY"
    attr_w.attribute_name = "sp_w"
    sep = nt.nodes.new("ShaderNodeSeparateXYZ")
    nt.links.new(attr_pt.outputs["Vector"], sep.inputs["Vector"])

    # self-check: the point itself
    chk = nt.nodes.new("ShaderNodeOutputAOV")
    chk.name = "sp_chk"  # in 3.4 `name` is the AOV name
    nt.links.new(attr_pt.outputs["Vector"], chk.inputs["Color"])
    chkw = nt.nodes.new("ShaderNodeOutputAOV")
    chkw.name = "sp_chkw"
    nt.links.new(attr_w.outputs["Fac"], chkw.inputs["Value"])

    try:
        node = nt.nodes.new(case["node"])
    except RuntimeError as e:
        raise OracleError("case %s: node type %r: %s" % (cid, case["node"], e))
    for k, v in case.get("props", {}).items():
        if not hasattr(node, k):
            raise OracleError("case %s: %s has no property %r" % (cid, case["node"], k))
        setattr(node, k, v)
    if case.get("exec"):
        exec(case["exec"], {"node": node, "bpy": bpy, "nt": nt})
    for k, v in case.get("inputs", {}).items():
        s = find_socket(node.inputs, k, "input", cid)
        if isinstance(v, (list, tuple)):
            cur = s.default_value
            if len(v) != len(cur):
                raise OracleError("case %s: input %s takes %d values, got %d" % (
                    cid, k, len(cur), len(v)))
            s.default_value = v
        else:
            s.default_value = v
    src = {"xyz": attr_pt.outputs["Vector"], "x": sep.outputs["X"], "y": sep.outputs["Y"],
           "z": sep.outputs["Z"], "w": attr_w.outputs["Fac"]}
    for k, v in case.get("bind", {}).items():
        if v not in src:
            raise OracleError("case %s: bind %s=%r: use one of xyz, x, y, z, w" % (cid, k, v))
        nt.links.new(src[v], find_socket(node.inputs, k, "input", cid))
    for o in case["outputs"]:
        s = find_socket(node.outputs, o, "output", cid)
        kind, idx = slot_of[(cid, o)]
        aov = nt.nodes.new("ShaderNodeOutputAOV")
        aov.name = "sp_%s%d" % (kind, idx)
        nt.links.new(s, aov.inputs["Value" if kind == "val" else "Color"])
    return mat


def read_exr(path):
    """An uncompressed scanline OpenEXR file (as Blender writes it with codec NONE) as a dict
    channel name -> (H, W) float32.  Only what this harness needs: FLOAT (and HALF, UINT)
    channels, compression NONE, one part."""
    with open(path, "rb") as f:
        data = f.read()
    if data[:4] != b"\x76\x2f\x31\x01":
        raise OracleError("%s: not an OpenEXR file" % path)
    if data[5] & (0x02 | 0x08 | 0x10):  # tiled, deep, multi-part (long names are fine)
        raise OracleError("%s: tiled / deep / multi-part EXR not supported" % path)
    pos, chans, comp, win = 8, [], None, None
    while data[pos] != 0:
        e = data.index(b"\0", pos)
        name = data[pos:e].decode()
        e2 = data.index(b"\0", e + 1)
        size = int.from_bytes(data[e2 + 1:e2 + 5], "little")
        val = data[e2 + 5:e2 + 5 + size]
        pos = e2 + 5 + size
        if name == "channels":
            q = 0
            while val[q] != 0:
                e = val.index(b"\0", q)
                cname = val[q:e].decode()
                ptype = int.from_bytes(val[e + 1:e + 5], "little")
                chans.append((cname, ptype))
                q = e + 1 + 16
        elif name == "compression":
            comp = val[0]
        elif name == "dataWindow":
            win = np.frombuffer(val, "<i4", 4)
    pos += 1
    if comp != 0:
        raise OracleError("%s: compressed (%s); the oracle renders with codec NONE" % (path, comp))
    x0, y0, x1, y1 = (int(v) for v in win)
    w, h = x1 - x0 + 1, y1 - y0 + 1
    offsets = np.frombuffer(data, "<u8", h, pos)
    dt = {0: "<u4", 1: "<f2", 2: "<f4"}
    out = {c: np.empty((h, w), np.float32) for c, _ in chans}
    for off in offsets:
        off = int(off)
        y = int.from_bytes(data[off:off + 4], "little", signed=True) - y0
        q = off + 8
        for c, t in chans:
            n = w * (4 if t != 1 else 2)
            out[c][y] = np.frombuffer(data, dt[t], w, q).astype(np.float32)
            q += n
    return out


def read_aov(chans, exr, name, ncomp):
    """The AOV `name` of the multilayer EXR as (H, W, ncomp) float32."""
    planes = []
    for suffix in (["X"] if ncomp == 1 else ["R", "G", "B"]):
        full = [c for c in chans if c.endswith("." + name + "." + suffix)]
        if len(full) != 1:
            raise OracleError("EXR %s: channel %s.%s not found once in %s" % (
                exr, name, suffix, sorted(chans)))
        planes.append(chans[full[0]])
    return np.stack(planes, 2)


def run(args):
    with open(args.spec) as f:
        spec = json.load(f)
    cases = spec["cases"]
    default_pts = spec.get("points")
    ids = set()
    all_pts, owner = [], []
    for ci, c in enumerate(cases):
        if c["id"] in ids or "/" in c["id"]:
            raise OracleError("case id %r is repeated or has a '/'" % c["id"])
        ids.add(c["id"])
        pts = c.get("points", default_pts)
        if not pts:
            raise OracleError("case %s: no points" % c["id"])
        for p in pts:
            p = list(p) + [0.0] * (4 - len(p))
            all_pts.append(p[:4])
            owner.append(ci)
    n = len(all_pts)
    width = max(min(args.width, n), 4)  # Blender renders at least 4 x 4 pixels
    height = max(int(math.ceil(n / width)), 4)

    scene = reset_scene(args.cpu_kernel)
    me = build_mesh(all_pts, width)

    # AOV slots: the i-th float output of a case goes to sp_val<i>, the i-th vector/colour one
    # to sp_col<i>; socket types come from a throw-away node of each type.
    probe = bpy.data.node_groups.new("sp_probe", "ShaderNodeTree")
    slot_of, nval, ncol = {}, 0, 0
    for c in cases:
        node = probe.nodes.new(c["node"])
        for k, v in c.get("props", {}).items():
            if hasattr(node, k):
                setattr(node, k, v)
        iv = ic = 0
        for o in c["outputs"]:
            s = find_socket(node.outputs, o, "output", c["id"])
            if s.type in FLOAT_TYPES:
                slot_of[(c["id"], o)] = ("val", iv)
                iv += 1
            elif s.type in COLOR_TYPES:
                slot_of[(c["id"], o)] = ("col", ic)
                ic += 1
            else:
                raise OracleError("case %s: output %s is a %s socket" % (c["id"], o, s.type))
        nval, ncol = max(nval, iv), max(ncol, ic)
    bpy.data.node_groups.remove(probe)

    for c in cases:
        me.materials.append(build_material(c, nval, ncol, slot_of))
    me.polygons.foreach_set("material_index", np.asarray(owner, np.int32))
    me.update()
    obj = bpy.data.objects.new("sp_oracle", me)
    scene.collection.objects.link(obj)

    cam_data = bpy.data.cameras.new("sp_cam")
    cam_data.type = "ORTHO"
    cam_data.ortho_scale = float(max(width, height))
    cam_data.sensor_fit = "AUTO"
    cam = bpy.data.objects.new("sp_cam", cam_data)
    cam.location = (width / 2.0, -height / 2.0, 10.0)
    scene.collection.objects.link(cam)
    scene.camera = cam
    scene.render.resolution_x = width
    scene.render.resolution_y = height
    scene.render.resolution_percentage = 100
    scene.render.pixel_aspect_x = scene.render.pixel_aspect_y = 1.0

    vl = scene.view_layers[0]
    vl.use_pass_combined = True
    for name, typ in [("sp_chk", "COLOR"), ("sp_chkw", "VALUE")] + \
            [("sp_val%d" % i, "VALUE") for i in range(nval)] + \
            [("sp_col%d" % i, "COLOR") for i in range(ncol)]:
        aov = vl.aovs.add()
        aov.name = name
        aov.type = typ

    work = args.work or tempfile.mkdtemp(prefix="sp_oracle_")
    os.makedirs(work, exist_ok=True)
    exr = os.path.join(work, "oracle.exr")
    scene.render.image_settings.file_format = "OPEN_EXR_MULTILAYER"
    scene.render.image_settings.color_depth = "32"
    scene.render.image_settings.exr_codec = "NONE"
    scene.render.filepath = exr
    if args.work:
        bpy.ops.wm.save_as_mainfile(filepath=os.path.join(work, "oracle.blend"))
    bpy.ops.render.render(write_still=True)
    if not os.path.exists(exr):
        raise OracleError("Blender wrote no %s" % exr)

    chans = read_exr(exr)

    def flat(img):
        return img.reshape(-1, img.shape[2])[:n]

    chk = flat(read_aov(chans, exr, "sp_chk", 3))
    chkw = flat(read_aov(chans, exr, "sp_chkw", 1))[:, 0]
    pts = np.asarray(all_pts, np.float32)
    bad = np.nonzero(~((chk == pts[:, :3]).all(1) & (chkw == pts[:, 3])))[0]
    if len(bad):
        i = bad[0]
        raise OracleError("self-check failed at %d of %d pixels: pixel %d gives point %s, "
                          "expected %s" % (len(bad), n, i, chk[i].tolist() + [chkw[i]],
                                           pts[i].tolist()))

    slots = {}
    for i in range(nval):
        slots[("val", i)] = flat(read_aov(chans, exr, "sp_val%d" % i, 1))
    for i in range(ncol):
        slots[("col", i)] = flat(read_aov(chans, exr, "sp_col%d" % i, 3))

    owner = np.asarray(owner)
    result = {}
    for ci, c in enumerate(cases):
        sel = np.nonzero(owner == ci)[0]
        result[c["id"] + "/points"] = pts[sel]
        for o in c["outputs"]:
            kind, idx = slot_of[(c["id"], o)]
            v = slots[(kind, idx)][sel]
            result[c["id"] + "/" + o] = v[:, 0] if kind == "val" else v
    tmp = args.out + ".tmp.npz"
    np.savez(tmp, **result)
    os.replace(tmp, args.out)
    print("node_oracle: %d cases, %d points, %dx%d pixels -> %s" % (len(cases), n, width, height,
                                                                     args.out))


def main():
    args = parse_args(sys.argv)
    try:
        run(args)
    except (OracleError, OSError, KeyError, ValueError) as e:
        print("node_oracle: error: %s" % e, file=sys.stderr)
        sys.exit(1)


if __name__ == "__main__":
    main()
