# SPDX-License-Identifier: GPL-3.0-or-later
"""Prepare Model: make an imported model a clean database model (undoable, reports its changes).

``prepare_model(context, roots, ...)`` (the operator ``synthpipe.prepare_model`` in
Object Properties > synthpipe, and ``cli.py prepare``) does, for every model root:

The roots are the selected objects' nearest ancestors marked *Export as model*, else their
topmost ancestors.

1. **Group** (several top-level objects selected, none of them a model yet, e.g. an OBJ
   import): a new empty becomes their parent, the root of one model; their world
   transforms are kept.
2. **Up axis**: ``AUTO`` keeps the orientation the model has in the viewport (an
   importer's axis conversion, a 90° X rotation on the objects, is applied in
   step 3); ``Y``, ``NEG_Y``, ``X``, ``NEG_X``, ``NEG_Z`` say which axis is the model's
   up now, and the model is turned about its root's origin so that axis becomes +Z.
3. **Apply rotation and scale** of the root and of every part whose data is used by
   that object only (as *Object > Apply > Rotation & Scale*, with the children
   kept in place; a mirroring scale flips the faces so they stay outwards).
   Parts that share their mesh with other objects (linked duplicates, instances)
   keep their transforms — the export applies them — and are reported.
4. **Origin** at the bottom centre of the model's evaluated vertices (``BOTTOM``),
   or at their centre (``CENTER``), or kept (``KEEP``); the model does not move.
5. **Size check**: the model's height against the real-world height of its class
   (models.CLASS_HEIGHTS or the class's size in the scene panel): a chair 50 m or
   1 mm tall is reported, and one whose Y or X extent fits the class's height
   better than Z is reported as probably lying on its side.
6. **Mark** the root *Export as model* (and set its class when one is given).
"""

import math

import bpy
import numpy as np
from mathutils import Matrix

from . import models

UP_ITEMS = (
    ('AUTO', "Auto", "Keep the orientation seen in the viewport (the importer's axis conversion, "
     "a rotation on the objects, is applied)"),
    ('Y', "+Y", "The model's up is +Y now (a Y-up model imported without axis conversion): "
     "turn +Y to +Z"),
    ('NEG_Y', "-Y", "The model's up is -Y now: turn -Y to +Z"),
    ('X', "+X", "The model's up is +X now: turn +X to +Z"),
    ('NEG_X', "-X", "The model's up is -X now: turn -X to +Z"),
    ('NEG_Z', "-Z", "The model is upside down: turn -Z to +Z"),
)
ORIGIN_ITEMS = (
    ('BOTTOM', "Bottom centre", "Origin at the centre of the bottom of the model's bounding box"),
    ('CENTER', "Centre", "Origin at the centre of the model's bounding box"),
    ('KEEP', "Keep", "Leave the origin where it is"),
)
# rotations (about the root's origin) that turn the named axis to +Z
_UP_ROT = {
    'Y': ((1, 0, 0), math.pi / 2), 'NEG_Y': ((1, 0, 0), -math.pi / 2),
    'X': ((0, 1, 0), -math.pi / 2), 'NEG_X': ((0, 1, 0), math.pi / 2),
    'NEG_Z': ((1, 0, 0), math.pi),
}


def _np(m):
    return np.array([list(r) for r in m], dtype=np.float64)


def _bl(m):
    return Matrix([list(map(float, r)) for r in m])


def _translation(v):
    m = np.eye(4)
    m[:3, 3] = v
    return m


def _rotation(axis, angle):
    m = np.eye(4)
    m[:3, :3] = np.array(Matrix.Rotation(angle, 3, axis))
    # exact quarter turns: sin/cos of pi/2 are not exactly 1/0 in floating point
    m[:3, :3] = np.round(m[:3, :3], 12)
    return m


def top_roots(objs):
    """The model roots of ``objs``: for each, its nearest ancestor (or itself) marked Export as
    model, else its topmost ancestor (each once, in name order)."""
    out = {}
    for o in objs:
        while o.parent is not None and not o.synthpipe.export:
            o = o.parent
        out[o.name] = o
    return [out[k] for k in sorted(out)]


def _descendants(root):
    """Every descendant of root, parents before children (name order at each level)."""
    out, level = [], [root]
    while level:
        nxt = []
        for o in level:
            for c in sorted(o.children, key=lambda c: c.name):
                out.append(c)
                nxt.append(c)
        level = nxt
    return out


def _rot_scale_text(m):
    m3 = m[:3, :3]
    sc = np.linalg.norm(m3, axis=0)
    if np.linalg.det(m3) < 0:
        sc = sc * np.array([-1, 1, 1])
    rx, ry, rz = models.degrees(m3 / np.where(sc != 0, np.abs(sc), 1))
    parts = []
    rot = [("X", rx), ("Y", ry), ("Z", rz)]
    if any(abs(a) > 1e-4 for _, a in rot):
        parts.append("rotation " + " ".join("%s %.4g°" % (n, a) for n, a in rot if abs(a) > 1e-4))
    if np.any(np.abs(sc - 1) > 1e-6):
        parts.append("scale " + " ".join("%.4g" % s for s in sc))
    return ", ".join(parts)


def _can_transform_data(obj):
    return obj.type in ('MESH', 'CURVE', 'SURFACE') and obj.data is not None


def _transform_data(obj, d, log):
    """Apply the 4x4 ``d`` to the object's own data (made single-user first if needed)."""
    if np.allclose(d, np.eye(4), rtol=0, atol=1e-12):
        return
    data = obj.data
    if data.users > 1:
        obj.data = data = data.copy()
        log.append("%s: its data '%s' was shared: made single-user to apply the transform"
                   % (obj.name, data.name))
    if obj.type == 'MESH':
        data.transform(_bl(d), shape_keys=True)
    else:
        data.transform(_bl(d))
    if np.linalg.det(d[:3, :3]) < 0 and obj.type == 'MESH':
        data.flip_normals()   # a mirroring transform: keep the faces' fronts outwards
    data.update()


def group_under_empty(context, roots, name):
    """A new empty at the world origin, parent of ``roots`` (their world transforms kept)."""
    coll = roots[0].users_collection[0] if roots[0].users_collection else \
        context.scene.collection
    empty = bpy.data.objects.new(name, None)
    empty.empty_display_type = 'PLAIN_AXES'
    coll.objects.link(empty)
    for r in roots:
        w = r.matrix_world.copy()
        r.parent = empty
        r.matrix_parent_inverse = Matrix.Identity(4)
        r.matrix_world = w
    return empty


def prepare_root(context, root, up='AUTO', apply=True, origin='BOTTOM', mark=True,
                 semantic_class="", log=None):
    """Prepare one model (see the module doc).  Returns its list of report lines."""
    log = [] if log is None else log
    context.view_layer.update()
    w_root = _np(root.matrix_world)
    t = w_root[:3, 3].copy()
    g = np.eye(4)
    if up != 'AUTO':
        axis, angle = _UP_ROT[up]
        g = _translation(t) @ _rotation(axis, angle) @ _translation(-t)
        log.append("%s: turned %s up to +Z (%g° about %s)" % (
            root.name, dict((k, n) for k, n, _ in UP_ITEMS)[up], math.degrees(angle),
            "XYZ"[axis.index(1)]))
    objs = [root] + _descendants(root)
    worlds = {o.name: _np(o.matrix_world) for o in objs}
    target = {}
    kept_shared = {}
    for o in objs:
        w = g @ worlds[o.name]
        rs = w.copy()
        rs[:3, 3] = 0
        if apply and not models.is_identity(rs) and o.type != 'EMPTY':
            if not _can_transform_data(o):
                if o.type in models.GEOMETRY_TYPES:
                    log.append("%s: its %s is kept (it cannot be applied to a %s; the export "
                               "applies it)" % (o.name, _rot_scale_text(w), o.type.lower()))
            elif any(m.type == 'ARMATURE' for m in getattr(o, "modifiers", ())):
                log.append("%s: its %s is kept (an armature deforms it; the export applies it)"
                           % (o.name, _rot_scale_text(w)))
            elif o.data.users > 1 and o != root:
                kept_shared.setdefault(o.data.name, []).append(o.name)
            else:
                target[o.name] = _translation(w[:3, 3])
                _transform_data(o, np.linalg.inv(target[o.name]) @ w, log)
                log.append("%s: applied %s" % (o.name, _rot_scale_text(w)))
                continue
        elif apply and o.type == 'EMPTY' and o == root and not models.is_identity(rs):
            target[o.name] = _translation(w[:3, 3])
            log.append("%s: applied %s to its children" % (o.name, _rot_scale_text(w)))
            continue
        target[o.name] = w
    for data_name, names in sorted(kept_shared.items()):
        log.append("%s: kept their transforms: they share the mesh '%s' (linked duplicates; the "
                   "export applies each one's transform)" % (", ".join(sorted(names)), data_name))
    for o in objs:   # parents before children
        o.matrix_world = _bl(target[o.name])
    context.view_layer.update()

    if origin != 'KEEP':
        dg = context.evaluated_depsgraph_get()
        b = models.vertex_bounds(root, dg)
        if b is None:
            log.append("%s: no vertices: origin kept" % root.name)
        else:
            lo, hi = b
            o_new = (lo + hi) / 2
            if origin == 'BOTTOM':
                o_new[2] = lo[2]
            n = _np(root.matrix_world)
            delta = o_new - n[:3, 3]
            if np.any(np.abs(delta) > 1e-9):
                n2 = _translation(delta) @ n
                kids = {c.name: _np(c.matrix_world) for c in root.children}
                if root.type != 'EMPTY':
                    if _can_transform_data(root):
                        _transform_data(root, np.linalg.inv(n2) @ n, log)
                    else:
                        log.append("%s: origin kept (a %s's data cannot be moved)"
                                   % (root.name, root.type.lower()))
                        n2 = n
                root.matrix_world = _bl(n2)
                for c in sorted(root.children, key=lambda c: c.name):
                    c.matrix_world = _bl(kids[c.name])
                context.view_layer.update()
                log.append("%s: origin moved to the %s of the model, (%s)" % (
                    root.name, "bottom centre" if origin == 'BOTTOM' else "centre",
                    ", ".join("%.4g" % x for x in o_new)))
    if semantic_class:
        root.synthpipe.semantic_class = semantic_class
    if mark and not root.synthpipe.export:
        root.synthpipe.export = True
        log.append("%s: marked Export as model" % root.name)
    dg = context.evaluated_depsgraph_get()
    b = models.vertex_bounds(root, dg)
    if b is not None:
        ext = b[1] - b[0]
        log.append("%s: size %.4g x %.4g x %.4g m (x, y, z)" % ((root.name,) + tuple(ext)))
        for msg in models.size_problems(ext, root.synthpipe.semantic_class.strip(),
                                        context.scene):
            log.append("%s: warning: %s" % (root.name, msg))
    return log


def prepare_model(context, objs, up='AUTO', apply=True, origin='BOTTOM', mark=True,
                  semantic_class="", group=True, name=""):
    """Prepare the models of ``objs`` (their topmost ancestors; several of them grouped
    under a new empty with ``group``).  Returns (roots, report lines)."""
    roots = top_roots(objs)
    log = []
    if group and len(roots) > 1 and not any(r.synthpipe.export for r in roots):
        colls = {c.name for r in roots for c in r.users_collection}
        if not name:
            name = next(iter(colls)) if len(colls) == 1 and \
                next(iter(colls)) != context.scene.collection.name else "Model"
        empty = group_under_empty(context, roots, name)
        log.append("%s: new empty, parent of %s" % (empty.name,
                                                   ", ".join(r.name for r in roots)))
        roots = [empty]
    for r in roots:
        prepare_root(context, r, up=up, apply=apply, origin=origin, mark=mark,
                     semantic_class=semantic_class, log=log)
    return roots, log


class SYNTHPIPE_OT_prepare_model(bpy.types.Operator):
    """Make the selected imported model a database model: apply rotation and scale, Z up, origin at the bottom centre, check its size, mark it for export"""
    bl_idname = "synthpipe.prepare_model"
    bl_label = "Prepare Model"
    bl_options = {'REGISTER', 'UNDO'}

    up_axis: bpy.props.EnumProperty(name="Up axis", items=UP_ITEMS, default='AUTO',
                                    description="The axis that is the model's up now")
    apply_transform: bpy.props.BoolProperty(
        name="Apply rotation & scale", default=True,
        description="Apply the rotation and scale of the root and of the parts whose data is "
                    "their own (the children keep their place)")
    origin: bpy.props.EnumProperty(name="Origin", items=ORIGIN_ITEMS, default='BOTTOM')
    group: bpy.props.BoolProperty(
        name="Group into one model", default=True,
        description="Several selected top-level objects (none of them marked as a model yet) "
                    "become one model under a new empty")
    mark: bpy.props.BoolProperty(name="Mark for export", default=True,
                                 description="Turn on Export as model on the model's root")

    @classmethod
    def poll(cls, context):
        return context.mode == 'OBJECT' and bool(context.selected_objects or context.object)

    def execute(self, context):
        objs = list(context.selected_objects) or [context.object]
        roots, log = prepare_model(context, objs, up=self.up_axis, apply=self.apply_transform,
                                   origin=self.origin, mark=self.mark, group=self.group)
        for line in log:
            print("synthpipe: prepare: " + line)
            self.report({'WARNING'} if ": warning: " in line else {'INFO'}, line)
        for r in roots:
            r.select_set(True)
        if roots:
            context.view_layer.objects.active = roots[0]
        self.report({'INFO'}, "Prepared %s (%d changes; details in the console)"
                    % (", ".join(r.name for r in roots), len(log)))
        return {'FINISHED'}


classes = (SYNTHPIPE_OT_prepare_model,)
