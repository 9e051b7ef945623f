# SPDX-License-Identifier: GPL-3.0-or-later
"""Models as artists have them: an object, a hierarchy or a collection instance as one model.

A model is the object marked *Export as model* (the **root**) together with its
**parts**:

- the root itself when it has a surface (mesh, curve, surface, metaball, text);
- its children, recursively (in name order), except a child that is marked for
  export itself (it is a model of its own, with its subtree) and objects hidden
  from renders (``hide_render``, reported);
- for an empty that instances a collection (*Add > Collection Instance*, also
  nested inside the hierarchy or inside the instanced collection), every
  object of that collection (``all_objects``, name order), placed as the
  instance places it (``instance_offset`` removed).

Objects without a surface (lights, cameras, armatures, ...) are no parts (a
warning names them; their children still are); empties are silent.

**Model space** is the world space translated so that the root's origin is at
0: every part's vertices go through its world matrix (the whole parent chain,
the instancer's matrix, unapplied rotation and scale included) and then the
root's world location is subtracted, so the model is exported as it looks in
the viewport and sits at its root's origin.  Mirroring (a negative
determinant) reverses the triangles' winding so that their front stays the
front; normals are transformed with the inverse transpose.  Everything is
computed in float64 and rounded to float32 once; a part whose model matrix is
exactly the identity (a lone object without rotation and scale) is not
transformed at all, so it exports the very bytes it did before hierarchies.

**Slots**: the parts in order (root first, then the depth-first walk); every
material slot of a part is a model slot, as for a single object, except that a
material already given a slot by an earlier part reuses that slot (a dummy
used by four legs is one slot).  A lone object's slots are exactly its
material slots.

**Instanced (linked-data) meshes** — objects sharing one mesh — are exported
once per instance, each with its own transform, into the model's one mesh
file (the .spm format has no instancing); without modifiers the shared mesh is
evaluated once and only transformed per instance.  Across models, models whose mesh
files have the same bytes share one file (export.py).
"""

import math

import numpy as np

GEOMETRY_TYPES = {'MESH', 'CURVE', 'SURFACE', 'META', 'FONT'}
MAX_DEPTH = 32   # nested collection instances deeper than this are refused


class Part:
    """One object of a model: ``obj`` (the original object), ``matrix`` (float64 4x4,
    its local space to model space), ``via`` (the collection-instance empties that
    placed it, outermost first) and ``slot_map`` (its material slot i -> model slot)."""
    __slots__ = ("obj", "matrix", "via", "slot_map")

    def __init__(self, obj, matrix, via):
        self.obj, self.matrix, self.via = obj, matrix, tuple(via)
        self.slot_map = []

    @property
    def label(self):
        return " > ".join([e.name for e in self.via] + [self.obj.name])


class Skipped:
    """An object of the model's tree that is not exported, and why (a warning)."""
    __slots__ = ("obj", "reason", "via")

    def __init__(self, obj, reason, via=()):
        self.obj, self.reason, self.via = obj, reason, tuple(via)

    @property
    def label(self):
        return " > ".join([e.name for e in self.via] + [self.obj.name])


def _mat(m):
    return np.array([list(r) for r in m], dtype=np.float64)


def world_matrix(obj, depsgraph=None):
    """The object's world matrix (float64), from the evaluated object when a depsgraph is given."""
    if depsgraph is not None:
        try:
            return _mat(obj.evaluated_get(depsgraph).matrix_world)
        except (RuntimeError, ReferenceError):
            pass
    return _mat(obj.matrix_world)


def _translation(v):
    m = np.eye(4)
    m[:3, 3] = v
    return m


def is_collection_instance(obj):
    return obj.type == 'EMPTY' and obj.instance_type == 'COLLECTION' and \
        obj.instance_collection is not None


def _by_name(objs):
    return sorted(objs, key=lambda o: o.name.encode("utf-8"))


def parts(root, depsgraph=None):
    """(parts, skipped) of the model whose root object is ``root`` (see the module doc)."""
    out, skipped = [], []
    w_root = world_matrix(root, depsgraph)
    to_model = _translation(-w_root[:3, 3])

    def add_obj(obj, world, via, depth, is_root=False):
        # world: the object's world matrix as the model places it
        if obj.hide_render and not is_root:
            skipped.append(Skipped(obj, "hidden from renders (Disable in Renders)", via))
            return False
        if obj.type in GEOMETRY_TYPES:
            out.append(Part(obj, to_model @ world, via))
        elif is_collection_instance(obj):
            coll = obj.instance_collection
            if depth >= MAX_DEPTH:
                skipped.append(Skipped(obj, "collection instances nested more than %d deep"
                                       % MAX_DEPTH, via))
                return True
            inst = world @ _translation(-np.array(coll.instance_offset, dtype=np.float64))
            for o in _by_name(coll.all_objects):
                add_obj(o, inst @ world_matrix(o, depsgraph), via + (obj,), depth + 1)
        elif obj.type != 'EMPTY':
            skipped.append(Skipped(obj, "a %s has no surface to export"
                                   % obj.type.lower().replace("_", " "), via))
        return True

    def walk(obj, depth):
        if not add_obj(obj, world_matrix(obj, depsgraph), (), 0, obj == root):
            return
        for child in _by_name(obj.children):
            if getattr(child.synthpipe, "export", False):
                continue  # a model of its own
            if obj.instance_type in ('VERTS', 'FACES'):
                # Blender renders only its copies at the parent's vertices / faces
                skipped.append(Skipped(child, "instanced at the vertices or faces of '%s' "
                                       "(make the instances real to export them)" % obj.name))
                continue
            walk(child, depth + 1)

    walk(root, 0)
    return out, skipped


def curve_without_surface(obj):
    """True for a curve object that certainly has no faces (no extrusion, bevel or fill, no
    modifiers that could make some): it exports nothing."""
    if obj.type != 'CURVE' or any(m.show_render for m in obj.modifiers):
        return False
    cu = obj.data
    if cu.extrude > 0 or cu.bevel_depth > 0 or \
            (cu.bevel_mode == 'OBJECT' and cu.bevel_object is not None):
        return False
    if cu.dimensions == '2D' and cu.fill_mode != 'NONE' and \
            any(sp.use_cyclic_u for sp in cu.splines):
        return False
    return True


def instancers(depsgraph):
    """Names of the original objects that make instances in the depsgraph (geometry nodes,
    particles, vertex/face instancing, collection instances)."""
    out = set()
    for inst in depsgraph.object_instances:
        if inst.is_instance and inst.parent is not None:
            out.add(inst.parent.original.name)
    return out


def is_lone(root):
    """True when the model of ``root`` is the root object alone (no other parts)."""
    ps, _ = parts(root)
    return len(ps) == 1 and ps[0].obj == root


def is_identity(m):
    return bool(np.array_equal(m, np.eye(4)))


def assign_slots(model_parts):
    """Fill every part's slot_map; returns [(part index, material slot index, material)] per
    model slot (the first part slot that made it)."""
    slots = []
    by_material = {}
    for pi, part in enumerate(model_parts):
        part.slot_map = []
        first_here = {}
        for i, ms in enumerate(part.obj.material_slots):
            mat = ms.material
            key = mat.name_full if mat is not None else None
            if key is not None and key in by_material and key not in first_here:
                part.slot_map.append(by_material[key])
                continue
            part.slot_map.append(len(slots))
            slots.append((pi, i, mat))
            if key is not None:
                first_here.setdefault(key, len(slots) - 1)
        for k, v in first_here.items():
            by_material.setdefault(k, v)
    return slots


def model_slot_sources(root, depsgraph=None):
    """(parts, skipped, slots) of a model: slots as assign_slots() gives them."""
    ps, sk = parts(root, depsgraph)
    return ps, sk, assign_slots(ps)


# --------------------------------------------------------------------------- geometry


def transform_arrays(matrix, pos, nrm, idx):
    """Apply a model matrix to .spm arrays (float64 maths, float32 result)."""
    if is_identity(matrix):
        return pos, nrm, idx
    m3 = matrix[:3, :3]
    p = pos.astype(np.float64) @ m3.T + matrix[:3, 3]
    det = float(np.linalg.det(m3))
    if nrm is not None:
        if abs(det) > 1e-300:
            nm = np.linalg.inv(m3).T
        else:
            nm = np.zeros((3, 3))
        n = nrm.astype(np.float64) @ nm.T
        length = np.sqrt(np.einsum("ij,ij->i", n, n))
        np.divide(n, length[:, None], out=n, where=length[:, None] > 0)
        n[length <= 0] = 0.0
        nrm = n.astype(np.float32)
    if det < 0:
        idx = idx[:, [0, 2, 1]].copy()
    return p.astype(np.float32), nrm, idx


class ModelError(ValueError):
    pass


def model_arrays(root, depsgraph, slot_count=None, warnings=None, needs_uv=None, color=None):
    """The .spm arrays (positions, normals, uvs or None, indices, slots) of the model of
    ``root`` in model space, every part concatenated.  ``needs_uv(model_slot) -> text or
    None`` names what needs UVs on a slot (a part without UVs using it is an error).
    Parts without faces are left out with a message in ``warnings`` (the objects that are no
    parts at all are validation warnings, model_problems).  With ``color`` (a colour
    attribute's name) a sixth array: its RGBA per vertex (meshio.arrays_from_mesh).  Raises
    ModelError (the message names the part)."""
    from . import meshio
    ps, skipped, slots = model_slot_sources(root, depsgraph)
    if slot_count is None:
        slot_count = len(slots)
    chunks = []
    lone = len(ps) == 1 and ps[0].obj == root
    makers = instancers(depsgraph) if depsgraph is not None else set()
    cache = {}   # mesh datablock -> its arrays, for parts that share a mesh without modifiers
    for part in ps:
        if part.obj.name in makers and warnings is not None:
            warnings.append("object '%s': the instances made by '%s' (geometry nodes, particles, "
                            "vertex or face instancing) are not exported: make them real "
                            "(Object > Apply > Visual Geometry to Mesh, or Realize Instances)"
                            % (root.name, part.label))
        n_own = len(part.obj.material_slots)
        key = None
        if part.obj.type == 'MESH' and not any(m.show_render for m in part.obj.modifiers) \
                and part.obj.data.shape_keys is None and part.obj.data.users > 1:
            key = (part.obj.data.name_full, max(n_own, 1))
        try:
            if key in cache:
                pos, nrm, uvs, idx, sl, col = cache[key]
            else:
                arr = meshio.mesh_arrays(part.obj, depsgraph, max(n_own, 1), color) \
                    if color is not None else meshio.mesh_arrays(part.obj, depsgraph,
                                                                 max(n_own, 1))
                pos, nrm, uvs, idx, sl = arr[:5]
                col = arr[5] if color is not None else None
                if key is not None:
                    cache[key] = (pos, nrm, uvs, idx, sl, col)
        except meshio.MeshError as exc:
            if lone:
                raise ModelError(str(exc)) from None
            if "no triangles" in str(exc):
                if warnings is not None and not curve_without_surface(part.obj):
                    warnings.append("object '%s': part '%s' is not exported: it has no faces "
                                    "(a curve without extrusion or bevel, loose edges or "
                                    "points; convert it to a mesh with faces)"
                                    % (root.name, part.label))
                continue
            raise ModelError("part '%s': %s" % (part.label, exc)) from None
        if n_own:
            smap = np.array(part.slot_map, dtype=np.uint16)
            sl = smap[np.minimum(sl, n_own - 1)]
        else:
            raise ModelError("part '%s' has no material slots" % part.label)
        if uvs is None and needs_uv is not None:
            for ms in sorted(set(int(s) for s in np.unique(sl))):
                why = needs_uv(ms)
                if why:
                    what = "the mesh" if lone else "part '%s'" % part.label
                    raise ModelError("%s has no UV map but %s needs UVs: add a UV map "
                                     "(UV > Unwrap or Smart UV Project)" % (what, why))
        pos, nrm, idx = transform_arrays(part.matrix, pos, nrm, idx)
        chunks.append((pos, nrm, uvs, idx, sl, col))
    if not chunks:
        raise ModelError("the model has no part with faces")
    if len(chunks) == 1:
        return chunks[0] if color is not None else chunks[0][:5]
    any_uv = any(c[2] is not None for c in chunks)
    pos = np.concatenate([c[0] for c in chunks])
    nrm = np.concatenate([c[1] for c in chunks])
    uvs = np.concatenate([c[2] if c[2] is not None else np.zeros((len(c[0]), 2), np.float32)
                          for c in chunks]) if any_uv else None
    offsets = np.cumsum([0] + [len(c[0]) for c in chunks[:-1]])
    idx = np.concatenate([c[3].astype(np.uint64) + np.uint64(o) for c, o in zip(chunks, offsets)])
    if len(pos) > 2**31 - 1 or len(idx) > 2**31 - 1:
        raise ModelError("the model is too large for the .spm format")
    sl = np.concatenate([c[4] for c in chunks])
    if color is not None:
        col = np.concatenate([c[5] for c in chunks])
        return pos, nrm, uvs, idx.astype(np.uint32), sl, col
    return pos, nrm, uvs, idx.astype(np.uint32), sl


def _corners(obj):
    return np.array([list(c) + [1.0] for c in obj.bound_box], dtype=np.float64)


def support_empties(root):
    """The empties below ``root`` (not below another model) marked as support surfaces."""
    out = []

    def walk(obj):
        for child in _by_name(obj.children):
            if getattr(child.synthpipe, "export", False):
                continue  # a model of its own
            if child.type == 'EMPTY' and child.synthpipe.support:
                out.append(child)
            walk(child)

    walk(root)
    return out


def supports(root, depsgraph=None):
    """The support surfaces of the model whose root is ``root``: a list of (name, (x0, y0),
    (x1, y1), z) in model space (world orientation, the root's location removed, as the
    mesh), sorted by name.  A marked empty's surface is the square [-size, size]^2 of its
    own X and Y at its own z = 0 (size: its display size), transformed by its world matrix;
    the rectangle is the XY bounds of the four corners and z their mean height (a tilted
    empty gives a level surface at its mean height)."""
    from .properties import slug
    w_root = world_matrix(root, depsgraph)
    out = []
    for e in support_empties(root):
        m = world_matrix(e, depsgraph)
        s = e.empty_display_size
        corners = np.array([[x, y, 0.0, 1.0] for x in (-s, s) for y in (-s, s)]) @ m.T
        pts = corners[:, :3] - w_root[:3, 3]
        name = e.synthpipe.db_id.strip() or slug(e.name, "support")
        out.append((name, (float(pts[:, 0].min()), float(pts[:, 1].min())),
                    (float(pts[:, 0].max()), float(pts[:, 1].max())), float(pts[:, 2].mean())))
    return sorted(out)


def bounds(root, depsgraph=None, world=False):
    """(lo, hi) of the model's parts (their bounding boxes' corners) in model space, or in
    world space with ``world``; None without parts."""
    ps, _ = parts(root, depsgraph)
    if not ps:
        return None
    shift = world_matrix(root, depsgraph)[:3, 3] if world else np.zeros(3)
    pts = np.concatenate([(_corners(p.obj) @ p.matrix.T)[:, :3] for p in ps]) + shift
    return pts.min(axis=0), pts.max(axis=0)


def vertex_bounds(root, depsgraph):
    """(lo, hi) of the evaluated vertices of the model's parts, in world space (exact)."""
    ps, _ = parts(root, depsgraph)
    shift = world_matrix(root, depsgraph)[:3, 3]
    lo, hi = np.full(3, np.inf), np.full(3, -np.inf)
    for p in ps:
        ev = p.obj.evaluated_get(depsgraph)
        try:
            me = ev.to_mesh()
        except RuntimeError:
            continue
        try:
            if me is None or len(me.vertices) == 0:
                continue
            co = np.empty(len(me.vertices) * 3, dtype=np.float32)
            me.vertices.foreach_get("co", co)
            w = co.reshape(-1, 3).astype(np.float64) @ p.matrix[:3, :3].T + p.matrix[:3, 3] + shift
            lo, hi = np.minimum(lo, w.min(axis=0)), np.maximum(hi, w.max(axis=0))
        finally:
            ev.to_mesh_clear()
    if not np.all(np.isfinite(lo)):
        return None
    return lo, hi


def size(root):
    """The largest extent of the model (metres), 0 without parts."""
    b = bounds(root)
    return float(np.max(b[1] - b[0])) if b is not None else 0.0


# --------------------------------------------------------------------------- UVs


# Attribute node names that read the UV map (the core's rule, render/shader/compile.c): any
# other name is the mesh's colour attribute
UV_ATTRIBUTE_NAMES = ("", "UVMap", "uv")


def _uv_walk(tree, start, seen, depth=0, colors=None):
    """Names of the nodes reachable backwards from ``start`` that need the mesh's UVs; the
    colour attributes that Attribute nodes read are added to ``colors`` (a set) if given."""
    found = []
    stack = [(start, None)]
    while stack:
        node, out_name = stack.pop()
        key = (tree.name_full if hasattr(tree, "name_full") else id(tree), node.name, out_name)
        if key in seen:
            continue
        seen.add(key)
        t = node.type
        if t == 'TEX_IMAGE' and not node.inputs["Vector"].is_linked:
            found.append("Image Texture '%s'" % node.name)
        elif t == 'UVMAP':
            found.append("UV Map '%s'" % node.name)
        elif t == 'TEX_COORD' and out_name == "UV":
            found.append("Texture Coordinate '%s' (UV)" % node.name)
        elif t == 'NORMAL_MAP' and node.space == 'TANGENT':
            found.append("Normal Map '%s' (tangent space)" % node.name)
        elif t == 'TANGENT' and node.direction_type == 'UV_MAP':
            found.append("Tangent '%s' (UV map)" % node.name)
        elif t == 'ATTRIBUTE' and colors is not None and node.attribute_type == 'GEOMETRY' \
                and node.attribute_name not in UV_ATTRIBUTE_NAMES:
            colors.add(node.attribute_name)
        elif t == 'GROUP' and node.node_tree is not None and depth < 16:
            inner = node.node_tree
            outs = [n for n in inner.nodes if n.type == 'GROUP_OUTPUT']
            for o in outs:
                found += _uv_walk(inner, o, seen, depth + 1, colors)
        for s in node.inputs:
            for link in s.links:
                if link.is_muted:
                    continue
                fn = link.from_node
                if fn.type == 'REROUTE':
                    stack.append((fn, None))
                else:
                    stack.append((fn, link.from_socket.name))
    return found


def material_uv_users(mat):
    """What in the material's active output needs UVs: a list of node descriptions."""
    if mat is None or not mat.use_nodes or mat.node_tree is None:
        return []
    tree = mat.node_tree
    outs = [n for n in tree.nodes if n.type == 'OUTPUT_MATERIAL']
    out = next((n for n in outs if n.is_active_output), outs[0] if outs else None)
    if out is None:
        return []
    return sorted(set(_uv_walk(tree, out, set())))


def material_color_names(mat):
    """The colour attributes that the material's active output reads (Attribute nodes): a
    sorted list of names."""
    if mat is None or not mat.use_nodes or mat.node_tree is None:
        return []
    tree = mat.node_tree
    outs = [n for n in tree.nodes if n.type == 'OUTPUT_MATERIAL']
    out = next((n for n in outs if n.is_active_output), outs[0] if outs else None)
    if out is None:
        return []
    names = set()
    _uv_walk(tree, out, set(), colors=names)
    return sorted(names)


def model_color_name(view, info):
    """The colour attribute a ModelInfo's mesh must carry: the one name the Attribute nodes of
    its slots' materials read, or None.  Raises ModelError when they read more than one (a
    .spm mesh carries one colour attribute)."""
    from . import validate
    names = {}
    for s in info.slots:
        for cand in validate.slot_candidates(view, s):
            for n in material_color_names(cand.material):
                names.setdefault(n, cand.material.name)
    if len(names) > 1:
        raise ModelError("its materials read the colour attributes %s; a synthpipe mesh carries "
                         "one: use one name" % ", ".join("'%s' (material '%s')" % kv
                                                         for kv in sorted(names.items())))
    return next(iter(names)) if names else None


def mesh_has_uvs(obj):
    """True / False for a mesh object whose UVs are known without evaluation; None when only
    the evaluation can tell (modifiers, curves, text)."""
    if obj.type != 'MESH':
        return None
    if any(m.show_render for m in obj.modifiers):
        return None
    return len(obj.data.uv_layers) > 0


# --------------------------------------------------------------------------- sizes

# Typical heights (metres) of common classes: (low, high).  A model far outside
# (below low / 3 or above high * 3) is reported: usually a unit (cm, mm, inch)
# problem of an import; one whose height is off (beyond low / 1.5, high * 1.5)
# while its X or Y extent is a typical height probably lies on its side (an
# axis problem).  Scene > synthpipe > Classes can set a height per class.
CLASS_HEIGHTS = {
    "chair": (0.6, 1.3), "stool": (0.4, 1.0), "sofa": (0.6, 1.2), "couch": (0.6, 1.2),
    "armchair": (0.6, 1.2), "bench": (0.4, 1.0), "table": (0.4, 1.2), "desk": (0.6, 1.0),
    "bed": (0.3, 1.5), "shelf": (0.3, 2.5), "bookshelf": (0.8, 2.5), "cabinet": (0.4, 2.5),
    "wardrobe": (1.5, 2.6), "door": (1.8, 2.6), "window": (0.4, 2.5), "lamp": (0.2, 2.0),
    "tv": (0.2, 1.4), "monitor": (0.2, 0.8), "laptop": (0.01, 0.4), "keyboard": (0.01, 0.06),
    "phone": (0.007, 0.2), "book": (0.01, 0.4), "cup": (0.05, 0.15), "mug": (0.07, 0.14),
    "glass": (0.05, 0.25), "bottle": (0.1, 0.45), "can": (0.08, 0.2), "bowl": (0.03, 0.15),
    "plate": (0.01, 0.05), "vase": (0.1, 0.8), "plant": (0.1, 2.5), "pot": (0.05, 0.6),
    "box": (0.02, 1.0), "crate": (0.2, 1.0), "barrel": (0.5, 1.2), "bin": (0.2, 1.2),
    "car": (1.2, 2.0), "truck": (2.0, 4.5), "bus": (2.5, 4.5), "bicycle": (0.8, 1.3),
    "motorcycle": (0.9, 1.5), "tire": (0.4, 1.2), "wheel": (0.4, 1.2), "person": (1.0, 2.1),
    "human": (1.0, 2.1), "dog": (0.2, 1.0), "cat": (0.2, 0.5), "tree": (1.0, 40.0),
    "traffic_sign": (0.3, 3.5), "road_sign": (0.3, 3.5), "sign": (0.2, 3.5),
    "traffic_light": (0.5, 6.0), "pole": (1.0, 12.0), "fridge": (0.8, 2.1),
    "refrigerator": (0.8, 2.1), "oven": (0.4, 1.0), "microwave": (0.2, 0.5),
    "toilet": (0.6, 0.9), "sink": (0.15, 1.0), "bathtub": (0.4, 0.7),
}
SLACK = 3.0          # outside [low / 3, high * 3]: a size (unit) warning
LYING_SLACK = 1.5    # outside [low / 1.5, high * 1.5] with X or Y in [low, high]: lying
# Without a class size: anything outside this is almost surely a unit problem.
GENERIC_RANGE = (0.002, 200.0)


def class_height_range(cls, scene=None):
    """(low, high, source) of the plausible heights of class ``cls`` or None."""
    if scene is not None:
        for c in scene.synthpipe.classes:
            if c.name.strip() == cls and getattr(c, "size", 0.0) > 0.0:
                return c.size / 2.0, c.size * 2.0, "the class's size %g m" % c.size
    r = CLASS_HEIGHTS.get(cls)
    if r is None:
        return None
    return r[0], r[1], "a %s is typically %g-%g m tall" % (cls.replace("_", " "), r[0], r[1])


def _fmt(x):
    if x >= 1.0:
        return "%.3g m" % x
    if x >= 0.01:
        return "%.3g cm" % (x * 100)
    return "%.3g mm" % (x * 1000)


def size_problems(extent, cls, scene=None):
    """Warnings (text) about a model of extent (dx, dy, dz) metres and class ``cls``."""
    dx, dy, dz = (float(v) for v in extent)
    out = []
    r = class_height_range(cls, scene) if cls else None
    if r is not None:
        lo, hi, why = r
        lying = None
        if dz < lo / LYING_SLACK or dz > hi * LYING_SLACK:
            for axis, d in (("Y", dy), ("X", dx)):
                if lo <= d <= hi:
                    lying = ("the model is %s tall but %s along %s, %s: it may lie on its side "
                             "(a %s-up import: Prepare Model with Up axis %s)"
                             % (_fmt(dz), _fmt(d), axis, why, axis, axis))
                    break
        if lying:
            out.append(lying)
        elif dz < lo / SLACK or dz > hi * SLACK:
            out.append("the model is %s tall, %s: check the scale (a unit problem of the "
                       "import?)" % (_fmt(dz), why))
    else:
        big = max(dx, dy, dz)
        if big > 0 and (big < GENERIC_RANGE[0] or big > GENERIC_RANGE[1]):
            out.append("the model is %s large: check the scale (a unit problem of the import?)"
                       % _fmt(big))
    return out


# --------------------------------------------------------------------------- problems


def model_problems(view):
    """The model problems of the view's models from the file (validate.Problem list):
    what the model is made of, empty slots, UVs, sizes."""
    from . import dbview, validate
    P = []
    Problem = validate.Problem
    mat_uv = {}
    db_uv = {d["id"]: bool(d["refs"]) for d in view.refdb.materials}

    def info_uv(info):
        """Text naming what needs UVs in a MatInfo, or None."""
        if info.material is not None:
            key = info.material.name_full
            if key not in mat_uv:
                mat_uv[key] = material_uv_users(info.material)
            users = mat_uv[key]
            return ("material '%s' (%s)" % (info.material.name, users[0])) if users else None
        return ("material '%s' (a texture)" % info.id) if db_uv.get(info.id) else None

    for mo in view.models:
        if mo.source != 'FILE':
            continue
        o = mo.obj
        ps, skipped = parts(o)
        for s in skipped:
            P.append(Problem('WARNING', 'PART_SKIPPED', 'OBJECT', mo.name,
                             "'%s' is not exported: %s" % (s.label, s.reason)))
        if o.type not in GEOMETRY_TYPES and not ps:
            if o.type == 'EMPTY':
                P.append(Problem('ERROR', 'NOT_GEOMETRY', 'OBJECT', mo.name,
                                 "an empty without parts: parent meshes to it or make it a "
                                 "collection instance"))
            else:
                P.append(Problem('ERROR', 'NOT_GEOMETRY', 'OBJECT', mo.name,
                                 "a %s object has no surface to export as a model"
                                 % o.type.lower()))
            continue
        lone = len(ps) == 1 and ps[0].obj == o
        for p in ps:
            if curve_without_surface(p.obj):
                P.append(Problem('ERROR' if lone else 'WARNING', 'PART_SKIPPED', 'OBJECT',
                                 mo.name, "'%s' is not exported: a curve without extrusion, "
                                 "bevel or fill has no faces (give it a bevel or convert it to "
                                 "a mesh)" % p.label))
        # slots: empty slots and parts without slots
        for p in ps:
            if len(p.obj.material_slots) == 0 and not lone:
                P.append(Problem('ERROR', 'NO_SLOTS', 'OBJECT', mo.name,
                                 "part '%s' has no material slots: give it a material (a dummy "
                                 "placeholder or a finished material)" % p.label))
            if not lone:
                for i, ms in enumerate(p.obj.material_slots):
                    if ms.material is None:
                        P.append(Problem('ERROR', 'EMPTY_SLOT', 'OBJECT', mo.name,
                                         "part '%s': material slot %d is empty" % (p.label, i)))
        # UVs: a part without UVs whose materials (or a slot's candidates) need them
        slot_uv = {}
        for s in mo.slots:
            why = None
            if s.kind in ('TAGS', 'TARGET', 'FIXED'):
                for cand in dbview.slot_candidates(view, s):
                    why = info_uv(cand)
                    if why:
                        if s.kind != 'FIXED':
                            why = "slot '%s' may get %s" % (s.name, why)
                        break
            slot_uv[s.index] = why
        assign_slots(ps)
        for p in ps:
            has = mesh_has_uvs(p.obj)
            if has is not False:
                continue
            for i in sorted(set(p.slot_map)):
                why = slot_uv.get(i)
                if why:
                    what = "the mesh" if lone else "part '%s'" % p.label
                    P.append(Problem('ERROR', 'NEEDS_UV', 'OBJECT', mo.name,
                                     "%s has no UV map but %s needs UVs: add a UV map "
                                     "(UV > Unwrap or Smart UV Project)" % (what, why)))
                    break
        # size
        b = bounds(o)
        if b is not None:
            for msg in size_problems(b[1] - b[0], mo.cls, view.scene):
                P.append(Problem('WARNING', 'SIZE', 'OBJECT', mo.name, msg))
    return P


def slot_uv_reasons(view, info):
    """{model slot index: what needs UVs} of a ModelInfo from the file (export)."""
    from . import dbview
    db_uv = {d["id"]: bool(d["refs"]) for d in view.refdb.materials}
    out = {}
    for s in info.slots:
        for cand in dbview.slot_candidates(view, s):
            if cand.material is not None:
                users = material_uv_users(cand.material)
                why = ("material '%s' (%s)" % (cand.material.name, users[0])) if users else None
            else:
                why = ("material '%s' (a texture)" % cand.id) if db_uv.get(cand.id) else None
            if why:
                out[s.index] = why if s.kind == 'FIXED' else \
                    "slot '%s' may get %s" % (s.name, why)
                break
    return out


def degrees(m):
    """Euler XYZ rotation (degrees) of a 3x3 rotation-and-scale matrix, for reports."""
    m = np.array(m, dtype=np.float64)
    sc = np.linalg.norm(m, axis=0)
    r = m / np.where(sc > 0, sc, 1)
    sy = math.hypot(r[0, 0], r[1, 0])
    if sy > 1e-6:
        x, y, z = math.atan2(r[2, 1], r[2, 2]), math.atan2(-r[2, 0], sy), math.atan2(r[1, 0],
                                                                                     r[0, 0])
    else:
        x, y, z = math.atan2(-r[1, 2], r[1, 1]), math.atan2(-r[2, 0], sy), 0.0
    return tuple(math.degrees(a) for a in (x, y, z))
