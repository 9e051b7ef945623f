"""scene_to_blender.py - build a synthpipe scene description in Blender 3.4 and
render it with Cycles (CPU) to a linear float RGBA OpenEXR.

    blender -b --factory-startup --python-exit-code 1 -P bench/cycles/scene_to_blender.py -- \
        --scene S.xml --db DIR --out OUT.exr [--spp N] [--width W --height H] \
        [--threads N] [--seed N] [--prim-dump PATH] [--save-blend FILE.blend]

The reference side of the Cycles agreement check (docs/cycles-agreement.md,
bench/cycles/compare.py).  Every convention follows docs/format-scene.md,
docs/format-mesh.md and docs/bsdf.md; where our renderer (native/src/render/render.c)
makes a choice that a Blender scene has to copy, the choice is named here.

- Geometry: `.spm` meshes are read with numpy; the primitives are written by
  tests/prim_dump (`--prim-dump`, sp__mesh_primitive + sp__mesh_write), so
  Blender gets byte-identical geometry.  Per-vertex normals become custom
  split normals (auto smooth on), a triangle with a zero vertex normal is
  flat, a mesh without normals is flat; UVs go to the UV map "UVMap";
  material index = slot.  matrix_world = the object's transform.
- Graph materials (docs/format-graph.md): the database material's <graph>
  rebuilt node for node (types, props, unlinked inputs, Value/RGB outputs,
  ramps, images, links, the surface and displacement outputs, displacement
  method Bump), with the slot's <set> values on the exposed sockets.  Curve
  nodes get a curve mapping that reproduces their table exactly
  (graph_to_blender.curve_mapping).
- Materials: one Principled BSDF (GGX) per slot.  Textures: Image Texture
  (Linear, Repeat, alpha Channel Packed so that alpha is filtered straight)
  after a Mapping node (Point: location = offset, rotation z = rotation,
  scale) on the UV.  Base color and emission textures are multiplied by the
  constant color (MixRGB Multiply), scalar textures replace the constant
  (first channel, Separate Color), normal maps go through a Normal Map node
  (tangent space) with the strength.  Alpha is a cut-out at 0.5, as our
  renderer does: Principled Alpha = round(alpha) (Math Round, alpha in [0, 1]).
- World: Texture Coordinate Generated -> Mapping (Point, rotation z = +the
  scene's rotation) -> Environment Texture (equirectangular, Linear) ->
  Background (strength = intensity).  No environment: a black world.
- Ground (<ground>, docs/format-scene.md#ground): the square plane of the
  scene's size at z = 0 (prim_dump's plane, so the same two triangles), UVs
  in metres (u = x, v = y, as our renderer), with its slot's material or,
  for a catcher without one, Blender's default Principled BSDF (our
  sp_material_params_default: base 0.8, roughness 0.5, specular 0.5, IOR
  1.45).  mode="catcher": the object's is_shadow_catcher, and the view
  layer's Shadow Catcher pass, written with Combined into a multilayer
  OpenEXR (ViewLayer.Combined.*, ViewLayer.Shadow Catcher.*: the names of
  our renderer's EXR).
- Lights: sun (strength W/m^2, angle), point (power W, radius = soft size),
  area (square, size, power), pointing along -Z of their object: the sun's
  -Z is the opposite of its `direction` (towards the sun), the area light's
  -Z is its `direction`.  A `temperature` multiplies the color by the same
  RGB as blackbody_rgb() of native/src/render/render.c (ported below).  Lights are
  invisible to camera rays, as in our renderer (it never shows a light
  directly).
- Camera: matrix_world = the camera matrix (-Z forward, +Y up, as Blender).
  sensor_fit HORIZONTAL, sensor width 36 mm:
    perspective:  angle = fov (horizontal)
    intrinsics:   lens = fx * 36 / W  (mm)
                  pixel aspect x : y = fy : fx  (Blender's pixel aspect makes
                                       fy differ from fx; both >= 1)
                  shift_x = (W/2 - cx) / W
                  shift_y = (cy - H/2) * fx / (fy * W)
                  (Blender's shifts are in units of the viewplane width, y up;
                  our cy counts down from the top).  skew != 0 cannot be
                  represented: error.
- Render: Cycles CPU, samples = spp, no adaptive sampling, no denoising, box
  pixel filter of width 1, max/diffuse/glossy/transmission/volume bounces =
  max_bounces - 1 (Cycles' N bounces are N + 1 scatterings, ours N), caustics on, Filter Glossy 0, no clamping, light threshold 0,
  film not transparent, view transform Standard, OpenEXR float RGBA (ZIP),
  resolution from the scene (or --width/--height, which rescale intrinsics as
  sp_frame_configure does), 100 %, fixed seed, --threads threads.

Any failure prints "scene_to_blender: error: ..." on stderr and exits with
status 1 (2 for a bad command line).
"""

import argparse
import math
import os
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ET

import numpy as np

import bpy
from mathutils import Matrix, Vector


class SceneError(Exception):
    pass


def fail(msg, status=1):
    sys.stderr.write("scene_to_blender: error: %s\n" % msg)
    sys.stderr.flush()
    sys.exit(status)


# --- command line -------------------------------------------------------------


def parse_args():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    p = argparse.ArgumentParser(prog="scene_to_blender.py",
                                description="Render a synthpipe scene description with Cycles.")
    p.add_argument("--scene", required=True, help="scene description (scene_NNNNNNNN.xml)")
    p.add_argument("--db", required=True, help="the materials database folder")
    p.add_argument("--out", required=True, help="output OpenEXR file")
    p.add_argument("--spp", type=int, help="samples per pixel (default: the scene's)")
    p.add_argument("--width", type=int, help="image width (default: the scene's)")
    p.add_argument("--height", type=int, help="image height (default: the scene's)")
    p.add_argument("--threads", type=int, default=0, help="render threads (0: automatic)")
    p.add_argument("--seed", type=int, default=0, help="Cycles seed (default 0)")
    p.add_argument("--prim-dump", help="the prim_dump program (needed for <primitive> objects)")
    p.add_argument("--save-blend", help="also save the built scene as this .blend file")

    def error(message):
        p.print_usage(sys.stderr)
        fail(message, 2)

    p.error = error
    a = p.parse_args(argv)
    for name in ("spp", "width", "height"):
        v = getattr(a, name)
        if v is not None and v < 1:
            fail("--%s must be >= 1" % name, 2)
    if (a.width is None) != (a.height is None):
        fail("give both --width and --height, or neither", 2)
    if a.threads < 0:
        fail("--threads must be >= 0", 2)
    return a


# --- the scene description ------------------------------------------------------


def nums(text, count, what):
    try:
        v = [float(x) for x in text.split()]
    except (ValueError, AttributeError):
        raise SceneError("%s: not numbers: %r" % (what, text))
    if len(v) != count or not all(math.isfinite(x) for x in v):
        raise SceneError("%s: expected %d finite numbers, got %r" % (what, count, text))
    return v


def num(el, attr, what=None):
    v = el.get(attr)
    if v is None:
        raise SceneError("<%s> has no %s attribute" % (el.tag, attr))
    return nums(v, 1, what or "<%s %s>" % (el.tag, attr))[0]


def child(el, tag):
    c = el.find(tag)
    if c is None:
        raise SceneError("<%s> has no <%s>" % (el.tag, tag))
    return c


def matrix_rows(text, what):
    m = nums(text, 16, what)
    rows = [m[0:4], m[4:8], m[8:12], m[12:16]]
    if rows[3] != [0.0, 0.0, 0.0, 1.0]:
        raise SceneError("%s: the last row must be 0 0 0 1" % what)
    return rows


def read_texture(el):
    t = el.find("texture")
    if t is None:
        return None
    return {
        "file": t.get("file"),
        "colorspace": t.get("colorspace", "linear"),
        "scale": nums(t.get("scale", "1 1"), 2, "texture scale"),
        "offset": nums(t.get("offset", "0 0"), 2, "texture offset"),
        "rotation": nums(t.get("rotation", "0"), 1, "texture rotation")[0],
    }


def read_slot(el):
    s = {"name": el.get("name"), "material": el.get("material")}
    g = el.find("graph")
    if g is not None:  # a shader-graph material: the database has the graph
        s["graph"] = True
        s["sets"] = {}
        for st in g.findall("set"):
            v = st.get("value", "").split()
            s["sets"][st.get("input")] = nums(" ".join(v), len(v), "<set value>")
        return s
    bc = child(el, "base_color")
    s["base_color"] = nums(bc.get("value"), 3, "base_color")
    s["base_color_tex"] = read_texture(bc)
    for k in ("metallic", "roughness", "specular", "ior", "transmission", "alpha"):
        c = child(el, k)
        s[k] = num(c, "value")
        s[k + "_tex"] = read_texture(c)
    e = child(el, "emission")
    s["emission_color"] = nums(e.get("color"), 3, "emission color")
    s["emission_strength"] = num(e, "strength")
    s["emission_tex"] = read_texture(e)
    n = child(el, "normal")
    s["normal_strength"] = num(n, "strength")
    s["normal_tex"] = read_texture(n)
    return s


def read_scene(path):
    try:
        root = ET.parse(path).getroot()
    except (ET.ParseError, OSError) as e:
        raise SceneError("%s: %s" % (path, e))
    if root.tag != "scene" or root.get("format") != "1":
        raise SceneError("%s: not a synthpipe scene description of format 1" % path)
    sc = {"path": path}
    img = child(root, "image")
    sc["width"] = int(img.get("width"))
    sc["height"] = int(img.get("height"))
    sc["spp"] = int(img.get("spp"))
    sc["max_bounces"] = int(img.get("max_bounces"))
    cam = child(root, "camera")
    c = {"projection": cam.get("projection"),
         "matrix": matrix_rows(child(cam, "matrix").text, "camera matrix")}
    if c["projection"] == "perspective":
        c["fov"] = num(cam, "fov")
    elif c["projection"] == "intrinsics":
        for k in ("fx", "fy", "cx", "cy", "skew"):
            c[k] = num(cam, k)
    else:
        raise SceneError("unknown camera projection %r" % c["projection"])
    sc["camera"] = c
    env = root.find("environment")
    sc["environment"] = None if env is None else {
        "file": env.get("file"), "rotation": num(env, "rotation"),
        "intensity": num(env, "intensity")}
    g = root.find("ground")
    sc["ground"] = None if g is None else {
        "mode": g.get("mode"), "size": g.get("size"),
        "slot": None if g.find("slot") is None else read_slot(g.find("slot"))}
    sc["lights"] = []
    for l in root.findall("light"):
        d = {"name": l.get("name"), "type": l.get("type"),
             "color": nums(l.get("color"), 3, "light color"),
             "temperature": None if l.get("temperature") is None else num(l, "temperature")}
        if d["type"] == "sun":
            d["direction"] = nums(l.get("direction"), 3, "sun direction")
            d["strength"] = num(l, "strength")
            d["angle"] = num(l, "angle")
        elif d["type"] == "point":
            d["position"] = nums(l.get("position"), 3, "light position")
            d["power"] = num(l, "power")
            d["radius"] = num(l, "radius")
        elif d["type"] == "area":
            d["position"] = nums(l.get("position"), 3, "light position")
            d["direction"] = nums(l.get("direction"), 3, "area light direction")
            d["power"] = num(l, "power")
            d["size"] = num(l, "size")
        else:
            raise SceneError("light %r: unknown type %r" % (d["name"], d["type"]))
        sc["lights"].append(d)
    sc["objects"] = []
    for o in root.findall("object"):
        d = {"name": o.get("name"), "instance": int(o.get("instance"))}
        mesh, prim = o.find("mesh"), o.find("primitive")
        if mesh is not None:
            d["mesh"] = mesh.get("file")
        elif prim is not None:
            d["primitive"] = (prim.get("shape"), prim.get("size"))
        else:
            raise SceneError("object %r has neither <mesh> nor <primitive>" % d["name"])
        d["transform"] = matrix_rows(child(o, "transform").text, "object transform")
        d["slots"] = [read_slot(s) for s in o.findall("slot")]
        # Object Info Random: the sampler's value (docs/format-scene.md); Cycles would hash
        # the object's name, so the graph materials of this object read it from a Value node
        rnd = o.get("random")
        for s in d["slots"]:
            s["random"] = nums(rnd, 1, "<object random>")[0] if rnd is not None else None
        if not d["slots"]:
            raise SceneError("object %r has no <slot>" % d["name"])
        sc["objects"].append(d)
    return sc


def db_file(db, rel, what):
    """A database-relative path, kept inside the folder (as the renderer does)."""
    if not rel or rel.startswith("/") or "\\" in rel or ".." in rel.split("/"):
        raise SceneError("%s %r: must be a relative path inside the database" % (what, rel))
    path = os.path.join(db, rel)
    real_db = os.path.realpath(db)
    if os.path.commonpath([real_db, os.path.realpath(path)]) != real_db:
        raise SceneError("%s %r leads out of the database folder" % (what, rel))
    if not os.path.isfile(path):
        raise SceneError("%s %r does not exist in %s" % (what, rel, db))
    return path


# --- .spm meshes ----------------------------------------------------------------


def read_spm(path):
    """docs/format-mesh.md, version 1, little-endian."""
    data = open(path, "rb").read()
    if len(data) < 28 or data[:8] != b"SPMESH1\0":
        raise SceneError("%s: not a synthpipe mesh" % path)
    version, flags, V, T, slot_count = np.frombuffer(data, "<u4", 5, 8).tolist()
    if version != 1 or flags & ~7:
        raise SceneError("%s: unsupported version %d or flags %#x" % (path, version, flags))
    has_n, has_uv, has_col = bool(flags & 1), bool(flags & 2), bool(flags & 4)
    size = 28 + V * (12 + 12 * has_n + 8 * has_uv + 16 * has_col) + 14 * T + 2 * (T % 2)
    if len(data) != size or V == 0 or T == 0:
        raise SceneError("%s: expected %d bytes, found %d" % (path, size, len(data)))
    off = 28
    def take(dtype, count, cols):
        nonlocal off
        a = np.frombuffer(data, dtype, count * cols, off)
        off += a.nbytes
        return a.reshape(count, cols) if cols > 1 else a
    pos = take("<f4", V, 3).astype(np.float64)
    nor = take("<f4", V, 3).astype(np.float64) if has_n else None
    uv = take("<f4", V, 2).astype(np.float64) if has_uv else None
    col = take("<f4", V, 4) if has_col else None
    idx = take("<u4", T, 3).astype(np.int64)
    slots = take("<u2", T, 1).astype(np.int64)
    if idx.max() >= V or slots.max() >= slot_count:
        raise SceneError("%s: index out of range" % path)
    if not (np.isfinite(pos).all() and (nor is None or np.isfinite(nor).all())
            and (uv is None or np.isfinite(uv).all())):
        raise SceneError("%s: non-finite vertex data" % path)
    return pos, nor, uv, idx, slots, col


def add_colors(me, col, mats):
    """The mesh's colour attribute (docs/format-mesh.md) under every name the materials'
    Attribute nodes read (the renderer reads it by any name but the UV map's)."""
    names = set()
    for m in mats:
        if m.node_tree is None:
            continue
        for n in m.node_tree.nodes:
            if n.bl_idname == "ShaderNodeAttribute" and n.attribute_type == "GEOMETRY" and \
                    n.attribute_name not in ("", "UVMap", "uv"):
                names.add(n.attribute_name)
    for name in sorted(names):
        a = me.attributes.new(name, "FLOAT_COLOR", "POINT")
        a.data.foreach_set("color", np.ascontiguousarray(col, np.float32).ravel())


def build_mesh(name, spm, slot_count):
    pos, nor, uv, idx, slots, _ = spm
    # a triangle naming a vertex twice has zero area (never hit by the
    # renderer) and is not a valid Blender face: leave it out
    ok = (idx[:, 0] != idx[:, 1]) & (idx[:, 1] != idx[:, 2]) & (idx[:, 0] != idx[:, 2])
    idx, slots = idx[ok], slots[ok]
    T = len(idx)
    me = bpy.data.meshes.new(name)
    me.vertices.add(len(pos))
    me.vertices.foreach_set("co", pos.astype(np.float32).ravel())
    me.loops.add(3 * T)
    me.loops.foreach_set("vertex_index", idx.astype(np.int32).ravel())
    me.polygons.add(T)
    me.polygons.foreach_set("loop_start", np.arange(0, 3 * T, 3, dtype=np.int32))
    me.polygons.foreach_set("loop_total", np.full(T, 3, dtype=np.int32))
    me.polygons.foreach_set("material_index", np.minimum(slots, slot_count - 1).astype(np.int32))
    if uv is not None:
        layer = me.uv_layers.new(name="UVMap")
        layer.data.foreach_set("uv", uv[idx].astype(np.float32).ravel())
    # the edges in the order the triangles first name them, (a, b) (b, c) (c, a), as the
    # renderer joins them for Random Per Island (docs/shader-nodes.md); Blender's own
    # calc_edges would order them by its hash table
    ends = np.stack([idx, np.roll(idx, -1, axis=1)], axis=2).reshape(-1, 2).astype(np.int64)
    key = np.minimum(ends[:, 0], ends[:, 1]) * (len(pos) + 1) + np.maximum(ends[:, 0], ends[:, 1])
    _, first, inverse = np.unique(key, return_index=True, return_inverse=True)
    order = np.argsort(first, kind="stable")
    rank = np.empty_like(order)
    rank[order] = np.arange(order.size)
    me.edges.add(order.size)
    me.edges.foreach_set("vertices", ends[first[order]].astype(np.int32).ravel())
    me.loops.foreach_set("edge_index", rank[inverse.reshape(-1)].astype(np.int32))
    me.update()
    if nor is not None:
        # the renderer: interpolated vertex normals, but a triangle with a
        # zero normal at one of its vertices is shaded with its geometric
        # normal (docs/format-mesh.md)
        corner = nor[idx]                                    # (T, 3, 3)
        zero = (np.abs(corner).sum(axis=2) == 0).any(axis=1)  # (T,)
        p = pos[idx]
        ng = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
        ln = np.linalg.norm(ng, axis=1, keepdims=True)
        ng = np.where(ln > 0, ng / np.where(ln > 0, ln, 1), [0.0, 0.0, 1.0])
        corner[zero] = ng[zero][:, None, :]
        cn = np.linalg.norm(corner, axis=2, keepdims=True)
        corner = corner / np.where(cn > 0, cn, 1)
        me.polygons.foreach_set("use_smooth", np.ones(T, dtype=bool))
        me.use_auto_smooth = True
        me.auto_smooth_angle = math.pi
        me.normals_split_custom_set([tuple(v) for v in corner.reshape(-1, 3)])
    else:
        me.polygons.foreach_set("use_smooth", np.zeros(T, dtype=bool))
    me.validate(clean_customdata=False)
    return me


def primitive_spm(prim_dump, shape, size, tmpdir):
    if not prim_dump:
        raise SceneError("the scene has a <primitive shape=%r>: give --prim-dump PATH "
                         "(tests/prim_dump from the build)" % shape)
    out = os.path.join(tmpdir, "%s_%s.spm" % (shape, size))
    if not os.path.exists(out):
        r = subprocess.run([prim_dump, shape, size, out], capture_output=True, text=True)
        if r.returncode != 0:
            raise SceneError("%s %s %s failed (%d): %s" % (prim_dump, shape, size, r.returncode,
                                                           r.stderr.strip()))
    return out


# --- materials ----------------------------------------------------------------


def colorspace_names():
    items = bpy.types.ColorManagedInputColorspaceSettings.bl_rna.properties["name"].enum_items
    return set(items.keys())


def load_image(db, tex, images, what):
    path = db_file(db, tex["file"], what)
    key = (path, tex["colorspace"])
    if key in images:
        return images[key]
    try:
        img = bpy.data.images.load(os.path.abspath(path), check_existing=False)
    except RuntimeError as e:
        raise SceneError("%s %r: Blender cannot load it: %s" % (what, tex["file"], e))
    names = colorspace_names()
    linear = "Linear" if "Linear" in names else "Linear Rec.709"
    if img.is_float:
        # float files (EXR, HDR) are linear whatever the colorspace says,
        # as in our renderer (texture.c)
        img.colorspace_settings.name = linear
    elif tex["colorspace"] == "srgb":
        img.colorspace_settings.name = "sRGB"
    else:
        img.colorspace_settings.name = "Non-Color"
    # alpha filtered straight, never premultiplied into the color
    img.alpha_mode = "CHANNEL_PACKED"
    images[key] = img
    return img


def texture_node(nt, db, tex, images, uvnode, what, x, y):
    """Image Texture after a Mapping node on the UV; returns the image node."""
    mp = nt.nodes.new("ShaderNodeMapping")
    mp.vector_type = "POINT"
    mp.location = (x - 400, y)
    mp.inputs["Location"].default_value = (tex["offset"][0], tex["offset"][1], 0.0)
    mp.inputs["Rotation"].default_value = (0.0, 0.0, math.radians(tex["rotation"]))
    mp.inputs["Scale"].default_value = (tex["scale"][0], tex["scale"][1], 1.0)
    nt.links.new(uvnode.outputs["UV"], mp.inputs["Vector"])
    it = nt.nodes.new("ShaderNodeTexImage")
    it.location = (x - 200, y)
    it.image = load_image(db, tex, images, what)
    it.interpolation = "Linear"
    it.extension = "REPEAT"
    it.projection = "FLAT"
    nt.links.new(mp.outputs["Vector"], it.inputs["Vector"])
    return it


def first_channel(nt, color_socket, x, y):
    try:
        sep = nt.nodes.new("ShaderNodeSeparateColor")
        sep.mode = "RGB"
        out = sep.outputs["Red"]
    except RuntimeError:
        sep = nt.nodes.new("ShaderNodeSeparateRGB")
        out = sep.outputs["R"]
    sep.location = (x, y)
    nt.links.new(color_socket, sep.inputs[0])
    return out


def multiply_color(nt, color_socket, rgb, x, y):
    mix = nt.nodes.new("ShaderNodeMixRGB")
    mix.blend_type = "MULTIPLY"
    mix.use_clamp = False
    mix.location = (x, y)
    mix.inputs["Fac"].default_value = 1.0
    nt.links.new(color_socket, mix.inputs["Color1"])
    mix.inputs["Color2"].default_value = (rgb[0], rgb[1], rgb[2], 1.0)
    return mix.outputs["Color"]


# --- shader-graph materials (docs/format-graph.md) ---------------------------------


def find_material_file(db, material_id):
    folder = os.path.join(db, "materials")
    for fn in sorted(os.listdir(folder)):
        if not fn.endswith(".xml") or fn.startswith("."):
            continue
        path = os.path.join(folder, fn)
        try:
            root = ET.parse(path).getroot()
        except ET.ParseError as e:
            raise SceneError("%s: %s" % (path, e))
        if root.get("id") == material_id:
            return path, root
    raise SceneError("material %r is not in %s" % (material_id, folder))


def socket_by_id(sockets, ident, what):
    for sock in sockets:
        if sock.identifier == ident:
            return sock
    raise SceneError("%s: Blender's node has no socket %r" % (what, ident))


def set_value(sock, text_or_list):
    v = text_or_list if isinstance(text_or_list, list) else [float(x) for x in text_or_list.split()]
    if len(v) == 1:
        sock.default_value = v[0]
    else:
        sock.default_value = tuple(v[:len(sock.default_value)])


def graph_image(db, im, images, what):
    cs = im.get("colorspace", "srgb")
    tex = {"file": im.get("file"), "colorspace": "srgb" if cs == "srgb" else "linear"}
    img = load_image(db, tex, images, what)
    if not img.is_float and cs == "linear":
        names = colorspace_names()
        img.colorspace_settings.name = "Linear" if "Linear" in names else "Linear Rec.709"
    return img


def build_graph_material(name, s, db, images):
    """The material's <graph> as a Cycles node tree: every node, its props,
    unlinked inputs and Value/RGB outputs, ramps, images and links, the
    slot's <set> values on the exposed sockets."""
    path, root = find_material_file(db, s["material"])
    g = root.find("graph")
    if g is None:
        raise SceneError("%s: material %r has no <graph>" % (path, s["material"]))
    mat = bpy.data.materials.new(name)
    mat.use_nodes = True
    mat.cycles.displacement_method = "BUMP"
    nt = mat.node_tree
    for n in list(nt.nodes):
        nt.nodes.remove(n)
    out = nt.nodes.new("ShaderNodeOutputMaterial")
    out.target = "CYCLES"
    nodes = {}
    for k, ne in enumerate(g.findall("node")):
        nid, ntype = ne.get("id"), ne.get("type")
        what = "%s: node %r (%s)" % (path, nid, ntype)
        try:
            node = nt.nodes.new("ShaderNode" + ntype)
        except RuntimeError as e:
            raise SceneError("%s: %s" % (what, e))
        node.location = (-300 * (k % 8), -250 * (k // 8))
        for pe in ne.findall("prop"):
            pname, pval = pe.get("name"), pe.get("value")
            cur = getattr(node, pname)
            if isinstance(cur, bool):
                setattr(node, pname, pval == "1")
            elif isinstance(cur, int):
                setattr(node, pname, int(pval))
            elif isinstance(cur, float):
                setattr(node, pname, float(pval))
            else:
                setattr(node, pname, pval)
        for ie in ne.findall("input"):
            set_value(socket_by_id(node.inputs, ie.get("name"), what), ie.get("value"))
        for oe in ne.findall("output"):
            set_value(socket_by_id(node.outputs, oe.get("name"), what), oe.get("value"))
        ramp = ne.find("ramp")
        if ramp is not None:
            cr = node.color_ramp
            cr.interpolation = ramp.get("interpolation", "LINEAR")
            cr.color_mode = ramp.get("color_mode", "RGB")
            cr.hue_interpolation = ramp.get("hue_interpolation", "NEAR")
            stops = ramp.findall("stop")
            while len(cr.elements) > 1:
                cr.elements.remove(cr.elements[-1])
            for i, st in enumerate(stops):
                el = cr.elements[0] if i == 0 else cr.elements.new(float(st.get("position")))
                el.position = float(st.get("position"))
                el.color = tuple(float(x) for x in st.get("color").split())
        if ne.find("curve") is not None:
            sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
            from graph_to_blender import GraphError, curve_mapping
            try:
                curve_mapping(node, ne.find("curve"), what)
            except GraphError as e:
                raise SceneError(str(e))
        im = ne.find("image")
        if im is not None:
            node.image = graph_image(db, im, images, what + " image")
        nodes[nid] = node
    random_value = None
    for le in g.findall("link"):
        fn, fs = le.get("from").split(".", 1)
        tn, ts = le.get("to").split(".", 1)
        what = "%s: link %s -> %s" % (path, le.get("from"), le.get("to"))
        src = socket_by_id(nodes[fn].outputs, fs, what)
        if (nodes[fn].bl_idname == "ShaderNodeObjectInfo" and fs == "Random"
                and s.get("random") is not None):
            # the scene's <object random>, which our renderer reads, instead of Cycles'
            # hash of the object's name
            if random_value is None:
                random_value = nt.nodes.new("ShaderNodeValue")
                random_value.outputs[0].default_value = s["random"]
            src = random_value.outputs[0]
        nt.links.new(src, socket_by_id(nodes[tn].inputs, ts, what))
    oe = g.find("output")
    sn, ss = oe.get("surface").split(".", 1)
    nt.links.new(socket_by_id(nodes[sn].outputs, ss, path), out.inputs["Surface"])
    if oe.get("displacement"):
        dn, ds = oe.get("displacement").split(".", 1)
        nt.links.new(socket_by_id(nodes[dn].outputs, ds, path), out.inputs["Displacement"])
    for xe in g.findall("expose"):
        if xe.get("name") not in s["sets"]:
            continue
        node = nodes[xe.get("node")]
        sockets = node.outputs if node.bl_idname in ("ShaderNodeValue", "ShaderNodeRGB") else node.inputs
        set_value(socket_by_id(sockets, xe.get("socket"), path), s["sets"][xe.get("name")])
    return mat


def build_material(name, s, db, images):
    if s.get("graph"):
        return build_graph_material(name, s, db, images)
    mat = bpy.data.materials.new(name)
    mat.use_nodes = True
    nt = mat.node_tree
    for n in list(nt.nodes):
        nt.nodes.remove(n)
    out = nt.nodes.new("ShaderNodeOutputMaterial")
    out.location = (400, 0)
    out.target = "CYCLES"
    bs = nt.nodes.new("ShaderNodeBsdfPrincipled")
    bs.location = (0, 0)
    nt.links.new(bs.outputs["BSDF"], out.inputs["Surface"])
    bs.distribution = "GGX"
    bs.subsurface_method = "RANDOM_WALK"
    inp = bs.inputs
    # the inputs our BSDF does not model, at the values it assumes (docs/bsdf.md)
    for k, v in (("Subsurface", 0.0), ("Specular Tint", 0.0), ("Anisotropic", 0.0),
                 ("Sheen", 0.0), ("Clearcoat", 0.0), ("Transmission Roughness", 0.0)):
        inp[k].default_value = v
    uvnode = None
    if any(s[k + "_tex"] for k in ("base_color", "metallic", "roughness", "specular", "ior",
                                   "transmission", "emission", "alpha", "normal")):
        uvnode = nt.nodes.new("ShaderNodeTexCoord")
        uvnode.location = (-1400, 0)
    y = 600

    def what(param):
        return "texture of slot %r (material %r, <%s>)" % (s["name"], s["material"], param)

    # base color: texture x constant
    bc = s["base_color"]
    inp["Base Color"].default_value = (bc[0], bc[1], bc[2], 1.0)
    if s["base_color_tex"]:
        it = texture_node(nt, db, s["base_color_tex"], images, uvnode, what("base_color"), -400, y)
        nt.links.new(multiply_color(nt, it.outputs["Color"], bc, -200, y), inp["Base Color"])
    y -= 300
    # scalars: the texture's first channel replaces the constant
    for key, sock in (("metallic", "Metallic"), ("roughness", "Roughness"),
                      ("specular", "Specular"), ("ior", "IOR"),
                      ("transmission", "Transmission")):
        inp[sock].default_value = s[key]
        if s[key + "_tex"]:
            it = texture_node(nt, db, s[key + "_tex"], images, uvnode, what(key), -400, y)
            nt.links.new(first_channel(nt, it.outputs["Color"], -200, y), inp[sock])
            y -= 300
    # emission: color (x texture), strength
    ec = s["emission_color"]
    inp["Emission"].default_value = (ec[0], ec[1], ec[2], 1.0)
    inp["Emission Strength"].default_value = s["emission_strength"]
    if s["emission_tex"]:
        it = texture_node(nt, db, s["emission_tex"], images, uvnode, what("emission"), -400, y)
        nt.links.new(multiply_color(nt, it.outputs["Color"], ec, -200, y), inp["Emission"])
        y -= 300
    # alpha: our renderer's cut-out at 0.5, round(a) for a in [0, 1]
    alpha_src = None
    if s["alpha_tex"]:
        it = texture_node(nt, db, s["alpha_tex"], images, uvnode, what("alpha"), -600, y)
        alpha_src = first_channel(nt, it.outputs["Color"], -400, y)
        y -= 300
    if alpha_src is not None or s["alpha"] < 1.0:
        rnd = nt.nodes.new("ShaderNodeMath")
        rnd.operation = "ROUND"
        rnd.use_clamp = True
        rnd.location = (-200, y)
        rnd.inputs[0].default_value = min(max(s["alpha"], 0.0), 1.0)
        if alpha_src is not None:
            nt.links.new(alpha_src, rnd.inputs[0])
        nt.links.new(rnd.outputs["Value"], inp["Alpha"])
    else:
        inp["Alpha"].default_value = 1.0
    # normal map
    if s["normal_tex"] and s["normal_strength"] > 0:
        it = texture_node(nt, db, s["normal_tex"], images, uvnode, what("normal"), -600, y)
        nm = nt.nodes.new("ShaderNodeNormalMap")
        nm.space = "TANGENT"
        nm.uv_map = "UVMap"
        nm.location = (-200, y)
        nm.inputs["Strength"].default_value = s["normal_strength"]
        nt.links.new(it.outputs["Color"], nm.inputs["Color"])
        nt.links.new(nm.outputs["Normal"], inp["Normal"])
    return mat


# --- world, lights, camera --------------------------------------------------------


def build_world(scene, env, db, images):
    world = bpy.data.worlds.new("synthpipe_world")
    scene.world = world
    world.use_nodes = True
    nt = world.node_tree
    for n in list(nt.nodes):
        nt.nodes.remove(n)
    out = nt.nodes.new("ShaderNodeOutputWorld")
    out.location = (400, 0)
    bg = nt.nodes.new("ShaderNodeBackground")
    bg.location = (200, 0)
    nt.links.new(bg.outputs["Background"], out.inputs["Surface"])
    if env is None:
        bg.inputs["Color"].default_value = (0.0, 0.0, 0.0, 1.0)
        bg.inputs["Strength"].default_value = 0.0
        world.cycles.sampling_method = "NONE"
        return
    tc = nt.nodes.new("ShaderNodeTexCoord")
    tc.location = (-600, 0)
    mp = nt.nodes.new("ShaderNodeMapping")
    mp.vector_type = "POINT"
    mp.location = (-400, 0)
    # docs/format-scene.md: m = Rz(+rotation) d, the Mapping node with +r
    mp.inputs["Rotation"].default_value = (0.0, 0.0, math.radians(env["rotation"]))
    et = nt.nodes.new("ShaderNodeTexEnvironment")
    et.location = (-200, 0)
    et.projection = "EQUIRECTANGULAR"
    et.interpolation = "Linear"
    et.image = load_image(db, {"file": env["file"], "colorspace": "linear"}, images,
                          "environment map")
    nt.links.new(tc.outputs["Generated"], mp.inputs["Vector"])
    nt.links.new(mp.outputs["Vector"], et.inputs["Vector"])
    nt.links.new(et.outputs["Color"], bg.inputs["Color"])
    bg.inputs["Strength"].default_value = env["intensity"]
    world.cycles.sampling_method = "AUTOMATIC"


def blackbody_rgb(t):
    """native/src/render/render.c blackbody_rgb: linear Rec.709, unit luminance."""
    X = Y = Z = 0.0
    nm = 380.0
    while nm <= 780.0:
        lam = nm * 1e-9
        planck = 1.0 / (lam ** 5 * (math.exp(1.4387769e-2 / (lam * t)) - 1.0))
        t1 = (nm - 442.0) * (0.0624 if nm < 442.0 else 0.0374)
        t2 = (nm - 599.8) * (0.0264 if nm < 599.8 else 0.0323)
        t3 = (nm - 501.1) * (0.0490 if nm < 501.1 else 0.0382)
        x = (0.362 * math.exp(-0.5 * t1 * t1) + 1.056 * math.exp(-0.5 * t2 * t2)
             - 0.065 * math.exp(-0.5 * t3 * t3))
        y1 = (nm - 568.8) * (0.0213 if nm < 568.8 else 0.0247)
        y2 = (nm - 530.9) * (0.0613 if nm < 530.9 else 0.0322)
        y = 0.821 * math.exp(-0.5 * y1 * y1) + 0.286 * math.exp(-0.5 * y2 * y2)
        z1 = (nm - 437.0) * (0.0845 if nm < 437.0 else 0.0278)
        z2 = (nm - 459.0) * (0.0385 if nm < 459.0 else 0.0725)
        z = 1.217 * math.exp(-0.5 * z1 * z1) + 0.681 * math.exp(-0.5 * z2 * z2)
        X += planck * x
        Y += planck * y
        Z += planck * z
        nm += 5.0
    if not Y > 0:
        return (1.0, 1.0, 1.0)
    X, Z, Y = X / Y, Z / Y, 1.0
    r = 3.2404542 * X - 1.5371385 * Y - 0.4985314 * Z
    g = -0.9692660 * X + 1.8760108 * Y + 0.0415560 * Z
    b = 0.0556434 * X - 0.2040259 * Y + 1.0572252 * Z
    c = [max(r, 0.0), max(g, 0.0), max(b, 0.0)]
    # sp__luminance: Rec.709 weights
    lum = 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]
    return tuple(v / lum for v in c) if lum > 0 else (1.0, 1.0, 1.0)


def rotation_z_to(direction):
    """A rotation taking +Z to the unit vector `direction`."""
    d = Vector(direction)
    if d.length == 0:
        raise SceneError("a light direction is zero")
    d.normalize()
    return Vector((0.0, 0.0, 1.0)).rotation_difference(d).to_matrix().to_4x4()


def build_light(scene, l):
    kind = {"sun": "SUN", "point": "POINT", "area": "AREA"}[l["type"]]
    data = bpy.data.lights.new("light_" + l["name"], kind)
    color = list(l["color"])
    if l["temperature"] is not None:
        if not l["temperature"] > 0:
            raise SceneError("light %r: temperature must be > 0" % l["name"])
        bb = blackbody_rgb(l["temperature"])
        color = [c * b for c, b in zip(color, bb)]
    # Blender's light color is a plain RGB multiplier of the strength; the
    # color property is limited to [0, 1] per channel in the UI but not in
    # Cycles' use of it: keep the largest channel as a factor of the energy
    m = max(color) if max(color) > 1.0 else 1.0
    data.color = [c / m for c in color]
    data.cycles.cast_shadow = True
    data.cycles.use_multiple_importance_sampling = True
    data.cycles.max_bounces = 1024
    obj = bpy.data.objects.new("light_" + l["name"], data)
    if kind == "SUN":
        data.energy = l["strength"] * m
        data.angle = math.radians(l["angle"])
        # the sun shines along its -Z, i.e. away from `direction`
        obj.matrix_world = rotation_z_to(l["direction"])
    elif kind == "POINT":
        data.energy = l["power"] * m
        data.shadow_soft_size = l["radius"]
        obj.matrix_world = Matrix.Translation(Vector(l["position"]))
    else:
        data.energy = l["power"] * m
        data.shape = "SQUARE"
        data.size = l["size"]
        # emits along its -Z = `direction`
        rot = rotation_z_to([-v for v in l["direction"]])
        obj.matrix_world = Matrix.Translation(Vector(l["position"])) @ rot
    # our renderer never shows a light to camera rays
    obj.visible_camera = False
    scene.collection.objects.link(obj)


def build_camera(scene, c, width, height, scene_w, scene_h):
    data = bpy.data.cameras.new("camera")
    data.type = "PERSP"
    data.sensor_fit = "HORIZONTAL"
    data.sensor_width = 36.0
    data.sensor_height = 36.0 * height / width
    data.clip_start = 1e-5
    data.clip_end = 1e7
    data.dof.use_dof = False
    scene.render.pixel_aspect_x = 1.0
    scene.render.pixel_aspect_y = 1.0
    if c["projection"] == "perspective":
        if not 0 < c["fov"] < 180:
            raise SceneError("camera fov %g is not in (0, 180)" % c["fov"])
        data.lens = 18.0 / math.tan(math.radians(c["fov"]) / 2)
        data.shift_x = data.shift_y = 0.0
    else:
        sx, sy = width / scene_w, height / scene_h  # as sp_frame_configure
        fx, fy = c["fx"] * sx, c["fy"] * sy
        cx, cy, skew = c["cx"] * sx, c["cy"] * sy, c["skew"] * sx
        if skew != 0:
            raise SceneError("camera intrinsics with skew %g: Blender's camera cannot "
                             "represent a skewed calibration matrix" % skew)
        if not (fx > 0 and fy > 0):
            raise SceneError("camera intrinsics: fx and fy must be > 0")
        data.lens = fx * 36.0 / width
        data.shift_x = (width / 2 - cx) / width
        data.shift_y = (cy - height / 2) * fx / (fy * width)
        if fx != fy:
            # pixel aspect x : y = fy : fx (Blender needs both in [1, 200])
            r = fy / fx
            ax, ay = (r, 1.0) if r >= 1 else (1.0, 1.0 / r)
            if max(ax, ay) > 200:
                raise SceneError("camera intrinsics: fx/fy = %g is beyond Blender's pixel "
                                 "aspect range (1/200 .. 200)" % (fx / fy))
            scene.render.pixel_aspect_x = ax
            scene.render.pixel_aspect_y = ay
    obj = bpy.data.objects.new("camera", data)
    obj.matrix_world = Matrix(c["matrix"])
    scene.collection.objects.link(obj)
    scene.camera = obj


# --- render settings ------------------------------------------------------------


def build_ground(scene, g, a, images, tmp):
    pos, nor, _uv, idx, slots, _col = read_spm(primitive_spm(a.prim_dump, "plane", g["size"], tmp))
    # UVs in metres, as our renderer
    me = build_mesh("mesh_ground", (pos, nor, pos[:, :2].copy(), idx, slots, None), 1)
    slot = g["slot"] or {
        "name": "ground", "material": "default", "base_color": [0.8, 0.8, 0.8],
        "base_color_tex": None, "metallic": 0.0, "roughness": 0.5, "specular": 0.5,
        "ior": 1.45, "transmission": 0.0, "alpha": 1.0, "emission_color": [0, 0, 0],
        "emission_strength": 0.0, "emission_tex": None, "normal_strength": 1.0,
        "normal_tex": None}
    for k in ("metallic", "roughness", "specular", "ior", "transmission", "alpha"):
        slot.setdefault(k + "_tex", None)
    me.materials.append(build_material("ground", slot, a.db, images))
    obj = bpy.data.objects.new("ground", me)
    scene.collection.objects.link(obj)
    if g["mode"] == "catcher":
        obj.is_shadow_catcher = True


def setup_render(scene, sc, a, width, height):
    r = scene.render
    r.engine = "CYCLES"
    cy = scene.cycles
    cy.device = "CPU"
    cy.feature_set = "SUPPORTED"
    cy.samples = a.spp or sc["spp"]
    cy.use_adaptive_sampling = False
    cy.use_denoising = False
    cy.use_preview_denoising = False
    cy.seed = a.seed
    cy.use_animated_seed = False
    cy.pixel_filter_type = "BOX"
    cy.filter_width = 1.0
    # our max_bounces N allows N scatterings (renderer.md, "Termination"); Cycles' N allows
    # N + 1 (its kernel gets max_bounce = N + 1 and stops a path when a scattering makes
    # the count reach it: 0 is direct light), so Cycles gets N - 1
    mb = max(sc["max_bounces"] - 1, 0)
    cy.max_bounces = mb
    cy.diffuse_bounces = mb
    cy.glossy_bounces = mb
    cy.transmission_bounces = mb
    cy.volume_bounces = mb
    # our alpha cut-outs do not count as bounces
    cy.transparent_max_bounces = 1024
    cy.min_light_bounces = 0
    cy.min_transparent_bounces = 0
    cy.caustics_reflective = True
    cy.caustics_refractive = True
    cy.blur_glossy = 0.0            # Filter Glossy: our path tracer does not blur
    cy.sample_clamp_direct = 0.0
    cy.sample_clamp_indirect = 0.0
    cy.light_sampling_threshold = 0.0
    cy.use_fast_gi = False
    cy.film_exposure = 1.0
    r.film_transparent = False
    r.use_motion_blur = False
    r.use_border = False
    r.use_persistent_data = False
    r.resolution_x = width
    r.resolution_y = height
    r.resolution_percentage = 100
    r.dither_intensity = 0.0
    r.use_compositing = False
    r.use_sequencer = False
    if a.threads:
        r.threads_mode = "FIXED"
        r.threads = a.threads
    else:
        r.threads_mode = "AUTO"
    scene.view_settings.view_transform = "Standard"
    scene.view_settings.look = "None"
    scene.view_settings.exposure = 0.0
    scene.view_settings.gamma = 1.0
    im = r.image_settings
    im.file_format = "OPEN_EXR"
    if sc.get("ground") and sc["ground"]["mode"] == "catcher":
        scene.view_layers[0].name = "ViewLayer"
        scene.view_layers[0].cycles.use_pass_shadow_catcher = True
        im.file_format = "OPEN_EXR_MULTILAYER"
    im.color_mode = "RGBA"
    im.color_depth = "32"
    im.exr_codec = "ZIP"
    r.use_file_extension = False
    r.filepath = os.path.abspath(a.out)


def main():
    a = parse_args()
    try:
        if not os.path.isdir(a.db):
            raise SceneError("database folder %r does not exist" % a.db)
        sc = read_scene(a.scene)
        width = a.width or sc["width"]
        height = a.height or sc["height"]
        if "#" in a.out:
            raise SceneError("the output path may not contain '#' (Blender's frame number)")
        out_dir = os.path.dirname(os.path.abspath(a.out))
        if not os.path.isdir(out_dir):
            raise SceneError("output folder %r does not exist" % out_dir)
        bpy.ops.wm.read_factory_settings(use_empty=True)
        scene = bpy.context.scene
        images = {}
        with tempfile.TemporaryDirectory(prefix="scene_to_blender.") as tmp:
            for o in sc["objects"]:
                if "mesh" in o:
                    spm_path = db_file(a.db, o["mesh"], "mesh file of object %r" % o["name"])
                else:
                    spm_path = primitive_spm(a.prim_dump, o["primitive"][0], o["primitive"][1], tmp)
                spm = read_spm(spm_path)
                me = build_mesh("mesh_" + o["name"], spm, len(o["slots"]))
                for k, s in enumerate(o["slots"]):
                    me.materials.append(build_material("%s.%s" % (o["name"], s["name"]), s,
                                                       a.db, images))
                if spm[5] is not None:
                    add_colors(me, spm[5], me.materials)
                obj = bpy.data.objects.new(o["name"], me)
                obj.matrix_world = Matrix(o["transform"])
                scene.collection.objects.link(obj)
            if sc["ground"]:
                build_ground(scene, sc["ground"], a, images, tmp)
        build_world(scene, sc["environment"], a.db, images)
        for l in sc["lights"]:
            build_light(scene, l)
        build_camera(scene, sc["camera"], width, height, sc["width"], sc["height"])
        setup_render(scene, sc, a, width, height)
        if a.save_blend:
            bpy.ops.wm.save_as_mainfile(filepath=os.path.abspath(a.save_blend), copy=True)
        if os.path.exists(a.out):
            os.remove(a.out)
        bpy.ops.render.render(write_still=True)
        if not os.path.isfile(a.out):
            raise SceneError("Cycles wrote no image to %s" % a.out)
    except SceneError as e:
        fail(str(e))
    except Exception as e:  # Blender API errors: still a clear message and status 1
        import traceback
        traceback.print_exc()
        fail("%s: %s" % (type(e).__name__, e))


if __name__ == "__main__":
    main()
