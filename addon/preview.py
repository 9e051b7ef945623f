"""The randomizer check (paper, section 3.2, figure 4): preview random materials.

"Preview variants" puts, beside the selected exported objects
(``Object.synthpipe.export``), a grid of ``Scene.synthpipe.preview_count``
variants of each of them in the collection "synthpipe preview".  A variant is
a linked duplicate (it shares the original's mesh data) whose dummy slots are
switched, at object level (``MaterialSlot.link = 'OBJECT'``), to finished
materials drawn by the sampler's own rules:

* the candidates of a slot are the compatible finished materials (a tags slot:
  universal materials sharing a tag; a target slot: targeted materials listing
  the target), every pool, in material-id byte order (addon/sampling.py);
* **coordinates**: the distinct names of the dummy slots of all the previewed
  objects, sorted byte-wise; slot name number ``d`` in that list is coordinate
  ``d`` (the same coordinate for a slot name on every object);
* variant ``k`` of page ``p`` is sample index ``i = p * N + k``
  (``N = preview_count``): point ``i`` of the Owen-scrambled Sobol sequence
  seeded with ``preview_seed`` (negative seeds are taken modulo 2^32), and slot
  ``s`` gets candidate ``min(floor(u_d * n), n - 1)`` with ``u_d`` coordinate
  ``d(s)`` of that point and ``n`` the number of candidates.

That is exactly what ``synthpipe sample`` resolves for a scenario with
``sequence="sobol-owen" seed=preview_seed``, one ``<object>`` whose
``<material slot="NAME"/>`` rules come in the sorted slot-name order (so that
they bind coordinates 0, 1, ...), the model on a later coordinate and
``restart="object.model"``: its sample ``j * samples + i`` shows model ``j``
(in id order) as the preview's variant of sample index ``i``
(``sampling.preview_scenario_xml``, the "Copy scenario" button).

Fixed slots (a finished material), empty slots and dummy slots without any
candidate keep their material; a slot without candidate is reported.  Every
datablock the preview creates is tagged with the ID property
``synthpipe_preview`` and "Remove preview" deletes all of them (objects, text
curves, the collection, a font it had to load), leaving the file as it was.
"""

import math

import bpy
from mathutils import Matrix, Vector

from . import sampling

COLLECTION_NAME = "synthpipe preview"
TAG = "synthpipe_preview"           # on every datablock the preview creates
KEY_SOURCES = "synthpipe_preview_sources"
KEY_PAGE = "synthpipe_preview_page"
KEY_INDEX = "synthpipe_preview_index"
KEY_SOURCE = "synthpipe_preview_source"

# --- the database view of the blend file --------------------------------------------

def _props(idblock):
    return getattr(idblock, "synthpipe", None)


def material_id(mat):
    """The database id of a material: db_id, else the slug of its name."""
    from . import properties
    return properties.material_db_id(mat)


def model_id(obj):
    """The database id of a model object: db_id, else the slug of its name."""
    from . import properties
    return properties.object_db_id(obj)


def is_dummy(mat):
    p = _props(mat)
    return bool(p) and getattr(p, "role", "FINISHED") == "DUMMY"


def finished_materials():
    """The finished materials an export writes (dbview.file_materials: role
    FINISHED, with users) as sampling.Material, ``ref`` = the Blender material,
    in byte-wise id order (equal ids, an export error, by material name)."""
    from . import dbview
    out = []
    for mat in dbview.file_materials():
        info = dbview.material_info(mat)
        out.append(sampling.Material(
            info.id, universal=info.universal, targeted=info.targeted,
            tags=info.tags, targets=info.targets, pools=sampling.pool_mask(info.pool),
            name=mat.name, ref=mat))
    out.sort(key=lambda m: (sampling.id_key(m.id), m.name))
    return out


def object_slots(obj):
    """sampling.Slot per material slot of ``obj``, named as the exporter names
    them (dbview.object_slots: the slug of the slot material's name, made
    unique with _2, _3, ...); None for an empty slot."""
    from . import dbview
    out = []
    for si in dbview.object_slots(obj):
        if si.kind == 'TAGS':
            out.append(sampling.Slot(si.name, "tags", tags=si.tags))
        elif si.kind == 'TARGET':
            out.append(sampling.Slot(si.name, "target", target=si.target))
        elif si.kind == 'FIXED':
            out.append(sampling.Slot(si.name, "fixed", material=si.material_id))
        else:
            out.append(None)
    return out


def slot_names(obj):
    """The exported slot name of each material slot of ``obj`` (None: empty slot)."""
    return [s.name if s is not None else None for s in object_slots(obj)]


def is_preview_object(obj):
    return bool(obj.get(TAG))


def preview_sources(context):
    """The selected exported objects (not preview copies), in model-id order."""
    objs = [o for o in context.selected_objects
            if not is_preview_object(o) and getattr(_props(o), "export", False)]
    return sorted(objs, key=lambda o: (sampling.id_key(model_id(o)), o.name))


def seed_value(seed):
    """The preview seed as the scenario's (non-negative) seed."""
    seed = int(seed)
    return seed if seed >= 0 else seed + (1 << 32)


def scene_settings(scene):
    p = _props(scene)
    count = int(getattr(p, "preview_count", 9)) if p else 9
    return {
        "count": max(1, min(64, count)),
        "seed": seed_value(getattr(p, "preview_seed", 0) if p else 0),
        "page": max(0, int(getattr(p, "preview_page", 0) if p else 0)),
        "spacing": float(getattr(p, "preview_spacing", 0.0) if p else 0.0),
    }


def plan_for(objs, seed, page, count):
    """(coordinate names, rows) of sampling.preview_plan for the objects
    ``objs``; models are keyed by object name."""
    models = {o.name: [s for s in object_slots(o) if s is not None] for o in objs}
    mats = finished_materials()
    names, rows = sampling.preview_plan(models, mats, seed, page, count)
    return names, rows


def random_setting(scene):
    """(mode, value) of the scene's Object Info Random setting for the randomizer check's
    scenarios (properties.preview_random), ('HASH', 0.5) without the properties."""
    p = _props(scene)
    return (getattr(p, "preview_random", "HASH") if p else "HASH",
            getattr(p, "preview_random_value", 0.5) if p else 0.5)


def matching_scenario(objs, seed, page, count, random=None):
    """The scenario whose samples resolve to the same materials (see the module doc);
    ``random``: the Object Info Random setting (random_setting)."""
    models = [[s for s in object_slots(o) if s is not None] for o in objs]
    names = sampling.preview_dimensions(models)
    return sampling.preview_scenario_xml({model_id(o) for o in objs}, names, seed,
                                         (page + 1) * count, random=random)


# --- building and removing the grid ------------------------------------------------

def _world_bbox(obj):
    """World bounds of the model of ``obj`` (all its parts, models.py)."""
    from . import models
    b = models.bounds(obj, world=True)
    if b is None:
        loc = obj.matrix_world.translation
        return Vector(loc), Vector(loc)
    return Vector(b[0].tolist()), Vector(b[1].tolist())


def _model_parts(obj):
    """(part object, world matrix, slot map) of every part of the model of ``obj``."""
    from . import models
    ps, _ = models.parts(obj)
    models.assign_slots(ps)
    shift = models.world_matrix(obj)[:3, 3]
    out = []
    for p in ps:
        m = p.matrix.copy()
        m[:3, 3] += shift
        out.append((p.obj, Matrix(m.tolist()), list(p.slot_map)))
    return out


def find_collections(data=None):
    data = data or bpy.data
    return [c for c in data.collections if c.get(TAG)]


def has_preview(data=None):
    data = data or bpy.data
    return bool(find_collections(data)) or any(o.get(TAG) for o in data.objects)


def remove_preview(data=None):
    """Delete every datablock the preview created.  Returns how many."""
    data = data or bpy.data
    n = 0
    objs = [o for o in data.objects if o.get(TAG)]
    curves = {o.data.name for o in objs if o.type == 'FONT' and o.data is not None}
    for o in objs:
        data.objects.remove(o, do_unlink=True)
        n += 1
    for c in [c for c in data.curves if c.get(TAG) or c.name in curves]:
        if c.get(TAG) and c.users == 0:
            data.curves.remove(c)
            n += 1
    for coll in find_collections(data):
        data.collections.remove(coll)
        n += 1
    used = set()
    for c in data.curves:
        for attr in ("font", "font_bold", "font_italic", "font_bold_italic"):
            f = getattr(c, attr, None)
            if f is not None:
                used.add(f.name)
    for f in [f for f in data.fonts if f.get(TAG)]:
        if f.name in used:
            del f[TAG]  # someone else uses it now: keep it, untagged
            continue
        f.user_clear()  # the builtin font keeps one user of its own
        data.fonts.remove(f)
        n += 1
    return n


def _label(coll, name, body, location, size):
    fonts_before = {f.name for f in bpy.data.fonts}
    cu = bpy.data.curves.new(name, type='FONT')
    cu[TAG] = 1
    for f in bpy.data.fonts:
        if f.name not in fonts_before:
            f[TAG] = 1  # loaded for the preview: removed with it
    cu.body = body
    cu.size = size
    cu.align_x = 'LEFT'
    cu.align_y = 'TOP'
    ob = bpy.data.objects.new(name, cu)
    ob[TAG] = 1
    ob.location = location
    coll.objects.link(ob)
    return ob


def build_preview(context, objs, page, settings=None):
    """Replace any preview by a new one of ``objs`` at ``page``.  Returns a
    report dict: names (coordinates), rows, missing (object, slot) pairs
    without candidate, and the created collection."""
    scene = context.scene
    context.view_layer.update()  # matrix_world and dimensions of fresh objects
    st = dict(settings or scene_settings(scene))
    count, seed = st["count"], st["seed"]
    remove_preview()
    names, rows = plan_for(objs, seed, page, count)

    coll = bpy.data.collections.new(COLLECTION_NAME)
    coll[TAG] = 1
    coll[KEY_SOURCES] = "\n".join(o.name for o in objs)
    coll[KEY_PAGE] = page
    scene.collection.children.link(coll)

    # layout: per object a block of cols x nrows cells (variant k in column
    # k % cols, row k // cols), the blocks side by side along +X, to the right
    # of the originals; a cell is pitch wide and pitch + label tall, the copy
    # at the top, its label (object, sample index, slot: material) below it
    boxes = [_world_bbox(o) for o in objs]
    size = max([max(hi - lo) for lo, hi in boxes] + [1e-3])
    # preview_spacing is a distance; 0 (or no property) means 1.5 x the largest size
    pitch = st["spacing"] if st["spacing"] > 0 else 1.5 * size
    cols = int(math.ceil(math.sqrt(count)))
    slots_of = {o.name: object_slots(o) for o in objs}
    parts_of = {o.name: _model_parts(o) for o in objs}
    labels = {}
    for obj in objs:
        for row in rows:
            lines = ["%s #%d" % (obj.name, row["index"])]
            for s, pos, m in row["choices"][obj.name]:
                if s.dummy:
                    lines.append("%s: %s" % (s.name, m.name if m is not None else "(no candidate)"))
            labels[(obj.name, row["index"])] = lines
    longest = max(len(line) for lines in labels.values() for line in lines)
    nlines = max(len(lines) for lines in labels.values())
    text = min(0.08 * pitch, 0.95 * pitch / (0.62 * max(longest, 1)))
    label_h = (nlines + 0.5) * text * 1.25
    cell_h = pitch + label_h
    x0 = max(hi.x for lo, hi in boxes) + pitch * 0.75
    ytop = max(hi.y for lo, hi in boxes)
    missing = []
    for j, (obj, (lo, hi)) in enumerate(zip(objs, boxes)):
        bx = x0 + j * (cols + 0.5) * pitch
        centre = (lo + hi) * 0.5
        slots = slots_of[obj.name]
        half = 0.5 * max(hi.y - lo.y, 0.0)
        for k, row in enumerate(rows):
            c, r = k % cols, k // cols
            cx = bx + (c + 0.5) * pitch
            cy = ytop - r * cell_h - 0.5 * pitch
            offset = Vector((cx - centre.x, cy - centre.y, 0.0))
            chosen = {s.name: m for (s, pos, m) in row["choices"][obj.name] if s.dummy}
            if k == 0:
                for s in slots:
                    if s is not None and s.dummy and chosen[s.name] is None:
                        missing.append((obj.name, s.name))
            # one linked duplicate per part of the model (a lone object: one copy of it)
            for part, world, smap in parts_of[obj.name]:
                dup = part.copy()  # linked duplicate: shares part.data
                dup.name = "%s #%d" % (obj.name, row["index"]) if part == obj else \
                    "%s #%d %s" % (obj.name, row["index"], part.name)
                dup[TAG] = 1
                dup[KEY_SOURCE] = obj.name
                dup[KEY_INDEX] = row["index"]
                if _props(dup) is not None and hasattr(_props(dup), "export"):
                    _props(dup).export = False
                dup.animation_data_clear()
                dup.constraints.clear()
                dup.parent = None
                dup.matrix_world = Matrix.Translation(offset) @ world
                coll.objects.link(dup)
                for pi, si in enumerate(smap):
                    s = slots[si]
                    if s is None or not s.dummy or chosen[s.name] is None:
                        continue
                    ms = dup.material_slots[pi]
                    ms.link = 'OBJECT'
                    ms.material = chosen[s.name].ref
            _label(coll, "%s #%d label" % (obj.name, row["index"]),
                   "\n".join(labels[(obj.name, row["index"])]),
                   (cx - 0.47 * pitch, min(cy - half, cy - 0.3 * pitch) - 0.3 * text, lo.z), text)
    first = rows[0]["index"]
    header = "synthpipe preview: seed %d, page %d, samples %d-%d (sobol-owen)\ncoordinates: %s" % (
        seed, page, first, first + count - 1,
        ", ".join("x%d=%s" % (d, n) for d, n in enumerate(names)) or "none")
    _label(coll, "synthpipe preview header", header,
           (x0, ytop + 0.3 * pitch, min(lo.z for lo, hi in boxes)), 0.08 * pitch)
    return {"names": names, "rows": rows, "missing": missing, "collection": coll}


def stored_sources(data=None):
    """The objects of the current preview (by name), if they still exist."""
    data = data or bpy.data
    for coll in find_collections(data):
        names = str(coll.get(KEY_SOURCES, "")).split("\n")
        objs = [data.objects.get(n) for n in names if n]
        objs = [o for o in objs if o is not None]
        if objs:
            return sorted(objs, key=lambda o: (sampling.id_key(model_id(o)), o.name))
    return []


# --- operators -------------------------------------------------------------

def _sources_or_selection(context):
    return stored_sources() or preview_sources(context)


def _run(op, context, objs, page):
    if not objs:
        op.report({'ERROR'}, "Select one or more objects marked for export (synthpipe: Export)")
        return {'CANCELLED'}
    p = _props(context.scene)
    if p is not None and hasattr(p, "preview_page"):
        p.preview_page = page
    try:
        res = build_preview(context, objs, page)
    except ValueError as e:
        op.report({'ERROR'}, str(e))
        return {'CANCELLED'}
    for obj_name, slot in res["missing"]:
        op.report({'WARNING'}, "%s: no finished material can fill slot '%s'" % (obj_name, slot))
    op.report({'INFO'}, "Previewed %d object(s), samples %d-%d" % (
        len(objs), res["rows"][0]["index"], res["rows"][-1]["index"]))
    return {'FINISHED'}


class SYNTHPIPE_OT_preview_variants(bpy.types.Operator):
    """Show random variants of the selected exported objects, with materials drawn as the sampler draws them"""
    bl_idname = "synthpipe.preview_variants"
    bl_label = "Preview variants"
    bl_options = {'REGISTER', 'UNDO'}

    @classmethod
    def poll(cls, context):
        return context.mode == 'OBJECT'

    def execute(self, context):
        objs = preview_sources(context) or stored_sources()
        return _run(self, context, objs, scene_settings(context.scene)["page"])


class SYNTHPIPE_OT_preview_next(bpy.types.Operator):
    """Show the next page of variants (the next preview_count sample indices)"""
    bl_idname = "synthpipe.preview_next"
    bl_label = "Next page"
    bl_options = {'REGISTER', 'UNDO'}

    @classmethod
    def poll(cls, context):
        return context.mode == 'OBJECT'

    def execute(self, context):
        st = scene_settings(context.scene)
        return _run(self, context, _sources_or_selection(context), st["page"] + 1)


class SYNTHPIPE_OT_preview_previous(bpy.types.Operator):
    """Show the previous page of variants"""
    bl_idname = "synthpipe.preview_previous"
    bl_label = "Previous page"
    bl_options = {'REGISTER', 'UNDO'}

    @classmethod
    def poll(cls, context):
        return context.mode == 'OBJECT' and scene_settings(context.scene)["page"] > 0

    def execute(self, context):
        st = scene_settings(context.scene)
        return _run(self, context, _sources_or_selection(context), max(0, st["page"] - 1))


class SYNTHPIPE_OT_preview_remove(bpy.types.Operator):
    """Delete the preview grid and everything it created"""
    bl_idname = "synthpipe.preview_remove"
    bl_label = "Remove preview"
    bl_options = {'REGISTER', 'UNDO'}

    @classmethod
    def poll(cls, context):
        return context.mode == 'OBJECT' and has_preview()

    def execute(self, context):
        n = remove_preview()
        self.report({'INFO'}, "Removed %d preview datablock(s)" % n)
        return {'FINISHED'}


def reads_object_random(mat):
    """Whether a material's node tree (node groups included) reads Object Info Random."""
    seen = set()

    def walk(tree):
        if tree is None or tree.name in seen:
            return False
        seen.add(tree.name)
        for n in tree.nodes:
            if n.bl_idname == "ShaderNodeObjectInfo" and not n.mute and \
                    n.outputs["Random"].is_linked:
                return True
            if n.bl_idname == "ShaderNodeGroup" and walk(n.node_tree):
                return True
        return False
    return bool(mat and mat.use_nodes and walk(mat.node_tree))


def random_readers(objs):
    """Names of the finished materials the objects' dummy slots may take, and of their own
    materials, that read Object Info Random (sorted)."""
    names = set()
    for o in objs:
        for ms in o.material_slots:
            if reads_object_random(ms.material):
                names.add(ms.material.name)
        for s in object_slots(o):
            if s is not None and s.dummy:
                for m in sampling.slot_candidates(finished_materials(), s):
                    mat = bpy.data.materials.get(m.name)
                    if reads_object_random(mat):
                        names.add(m.name)
    return sorted(names)


class SYNTHPIPE_OT_preview_copy_scenario(bpy.types.Operator):
    """Copy to the clipboard a scenario that synthpipe sample resolves to the same materials as this preview"""
    bl_idname = "synthpipe.preview_copy_scenario"
    bl_label = "Copy scenario"
    bl_options = {'REGISTER'}

    def execute(self, context):
        objs = _sources_or_selection(context)
        if not objs:
            self.report({'ERROR'}, "Select one or more objects marked for export")
            return {'CANCELLED'}
        st = scene_settings(context.scene)
        context.window_manager.clipboard = matching_scenario(
            objs, st["seed"], st["page"], st["count"], random_setting(context.scene))
        self.report({'INFO'}, "Scenario copied to the clipboard")
        return {'FINISHED'}


class SYNTHPIPE_PT_preview(bpy.types.Panel):
    """Randomizer check: preview random materials on the selected models"""
    bl_label = "Randomizer check"
    bl_idname = "SYNTHPIPE_PT_preview"
    bl_space_type = 'VIEW_3D'
    bl_region_type = 'UI'
    bl_category = "synthpipe"

    def draw(self, context):
        layout = self.layout
        scene = context.scene
        p = _props(scene)
        if p is None:
            layout.label(text="synthpipe properties are not registered", icon='ERROR')
            return
        col = layout.column(align=True)
        for attr in ("preview_count", "preview_seed", "preview_spacing"):
            if hasattr(p, attr):
                col.prop(p, attr)
        if hasattr(p, "preview_random"):
            row = layout.row(align=True)
            row.prop(p, "preview_random", text="Random")
            if p.preview_random == 'FIXED':
                row.prop(p, "preview_random_value", text="")
            readers = random_readers(preview_sources(context) or stored_sources())
            if readers:
                layout.label(text="Object Info Random: " + ", ".join(readers), icon='INFO')
        objs = preview_sources(context)
        shown = stored_sources()
        row = layout.row()
        row.scale_y = 1.3
        row.operator(SYNTHPIPE_OT_preview_variants.bl_idname, icon='MOD_ARRAY')
        st = scene_settings(scene)
        row = layout.row(align=True)
        row.operator(SYNTHPIPE_OT_preview_previous.bl_idname, text="", icon='TRIA_LEFT')
        n = st["count"]
        row.label(text="Page %d: samples %d-%d" % (st["page"], st["page"] * n,
                                                   st["page"] * n + n - 1))
        row.operator(SYNTHPIPE_OT_preview_next.bl_idname, text="", icon='TRIA_RIGHT')
        layout.operator(SYNTHPIPE_OT_preview_remove.bl_idname, icon='TRASH')
        box = layout.box()
        targets = shown or objs
        if not targets:
            box.label(text="Select exported objects", icon='INFO')
            return
        box.label(text=("Showing" if shown else "Selected") + ": %d model(s)" % len(targets))
        models = [[s for s in object_slots(o) if s is not None] for o in targets]
        names = sampling.preview_dimensions(models)
        mats = finished_materials()
        colb = box.column(align=True)
        for d, name in enumerate(names):
            colb.label(text="x%d: slot %s" % (d, name))
        for o, slots in zip(targets, models):
            for s in slots:
                if s.dummy and not sampling.slot_candidates(mats, s):
                    colb.label(text="%s / %s: no candidate" % (o.name, s.name), icon='ERROR')
        box.operator(SYNTHPIPE_OT_preview_copy_scenario.bl_idname, icon='COPYDOWN')


classes = (
    SYNTHPIPE_OT_preview_variants,
    SYNTHPIPE_OT_preview_next,
    SYNTHPIPE_OT_preview_previous,
    SYNTHPIPE_OT_preview_remove,
    SYNTHPIPE_OT_preview_copy_scenario,
    SYNTHPIPE_PT_preview,
)
