# SPDX-License-Identifier: GPL-3.0-or-later
"""The ``View``: the database an export would produce, collected from bpy data
(the file's finished materials, marked objects and worlds; for kinds left
out of the export scope, the items of the reference database), and the
candidate materials of each dummy slot."""

import bpy

from . import models
from .properties import (is_token, material_db_id, material_effects, material_kind, names,
                         object_db_id, slug)
from .reference import reference_db, scene_db_path

SCOPES = ('MATERIALS', 'MODELS', 'ENVIRONMENTS')


def idsort(items, key=lambda x: x):
    """Sorted byte-wise by id, the database order."""
    return sorted(items, key=lambda x: key(x).encode("utf-8"))


class MatInfo:
    __slots__ = ("id", "name", "kind", "tags", "targets", "pool", "source", "material",
                 "effects")

    def __init__(self, id, name, kind, tags, targets, pool, source, material=None,
                 effects=None):
        self.id, self.name, self.kind = id, name, kind
        self.tags, self.targets, self.pool = tags, targets, pool
        self.source, self.material = source, material
        self.effects = effects  # the <effects accept> list, None: the class decides

    @property
    def universal(self):
        return self.kind in ("universal", "both")

    @property
    def targeted(self):
        return self.kind in ("targeted", "both")


class SlotInfo:
    __slots__ = ("index", "name", "kind", "tags", "target", "material_id", "material")

    def __init__(self, index, name, kind, tags=(), target="", material_id="", material=None):
        self.index, self.name, self.kind = index, name, kind  # kind: TAGS TARGET FIXED EMPTY
        self.tags, self.target = list(tags), target
        self.material_id, self.material = material_id, material


class ModelInfo:
    __slots__ = ("id", "name", "cls", "tags", "pool", "slots", "source", "obj", "supports")

    def __init__(self, id, name, cls, tags, pool, slots, source, obj=None, supports=()):
        self.id, self.name, self.cls, self.tags, self.pool = id, name, cls, tags, pool
        self.slots, self.source, self.obj = slots, source, obj
        self.supports = list(supports)  # (name, (x0, y0), (x1, y1), z): models.supports


class EnvInfo:
    __slots__ = ("id", "name", "world", "node", "image", "tags", "pool", "intensity", "source")

    def __init__(self, **kw):
        for k in self.__slots__:
            setattr(self, k, kw.get(k))


class View:
    def __init__(self, scene, scope, refdb):
        self.scene = scene
        self.scope = scope
        self.refdb = refdb
        self.materials = []
        self.models = []
        self.environments = []
        self.dummies = []      # bpy dummy materials with users
        self.analyses = {}     # material name -> nodes.MaterialExport


def scene_scope(scene):
    p = scene.synthpipe
    s = set()
    if p.export_materials:
        s.add('MATERIALS')
    if p.export_models:
        s.add('MODELS')
    if p.export_environments:
        s.add('ENVIRONMENTS')
    return s


def file_materials():
    """The FINISHED materials of the file that an export writes (users > 0)."""
    return [m for m in bpy.data.materials
            if not m.is_grease_pencil and m.synthpipe.role == 'FINISHED' and m.users > 0]


def dummy_materials():
    return [m for m in bpy.data.materials
            if not m.is_grease_pencil and m.synthpipe.role == 'DUMMY' and m.users > 0]


def export_objects(scene):
    return [o for o in scene.objects if o.synthpipe.export]


def material_info(mat):
    p = mat.synthpipe
    kind = material_kind(mat)
    return MatInfo(material_db_id(mat), mat.name, kind,
                   sorted(set(names(p.tags))) if p.universal else [],
                   sorted(set(names(p.targets))) if p.targeted else [],
                   p.pool, 'FILE', mat, material_effects(mat))


def dummy_slot(mat, index=0, name=None):
    p = mat.synthpipe
    if p.dummy_kind == 'TAGS':
        return SlotInfo(index, name or slug(mat.name, "slot"), 'TAGS',
                        tags=sorted(set(names(p.dummy_tags))), material=mat)
    return SlotInfo(index, name or slug(mat.name, "slot"), 'TARGET',
                    target=p.dummy_target.strip(), material=mat)


def object_slots(obj):
    """SlotInfo per slot of the model of ``obj``, unique names: for a lone object slot i =
    material slot i; for a hierarchy or collection instance the slots of its parts
    (models.assign_slots: a material already given a slot by an earlier part reuses it)."""
    out = []
    used = set()
    ps, _ = models.parts(obj)
    for i, (_, _, mat) in enumerate(models.assign_slots(ps)):
        base = slug(mat.name, "slot") if mat is not None else "slot_%d" % i
        name, n = base, 2
        while name in used:
            name = "%s_%d" % (base, n)
            n += 1
        used.add(name)
        if mat is None:
            out.append(SlotInfo(i, name, 'EMPTY'))
        elif mat.synthpipe.role == 'DUMMY':
            out.append(dummy_slot(mat, i, name))
        else:
            out.append(SlotInfo(i, name, 'FIXED', material_id=material_db_id(mat), material=mat))
    return out


def find_world_environment(world):
    """(Environment Texture node, Background node or None) of a world, or (None, None)."""
    tree = world.node_tree if world.use_nodes else None
    if tree is None:
        return None, None
    envs = [n for n in tree.nodes if n.type == 'TEX_ENVIRONMENT']
    if not envs:
        return None, None
    outs = [n for n in tree.nodes if n.type == 'OUTPUT_WORLD']
    out = next((n for n in outs if n.is_active_output), outs[0] if outs else None)
    # walk back from the output: the environment texture that reaches it
    if out is not None:
        stack, seen, bg_of = [(out, None)], set(), {}
        while stack:
            node, bg = stack.pop()
            if node.name in seen:
                continue
            seen.add(node.name)
            if node.type == 'BACKGROUND' and bg is None:
                bg = node
            if node.type == 'TEX_ENVIRONMENT':
                return node, bg
            for s in node.inputs:
                for link in s.links:
                    stack.append((link.from_node, bg))
    return sorted(envs, key=lambda n: n.name)[0], None


def _world_prop(world, key, default=None):
    try:
        v = world.get(key)
    except TypeError:
        v = None
    return default if v is None else v


def world_env_info(world):
    node, bg = find_world_environment(world)
    if node is None:
        return None
    wid = str(_world_prop(world, "synthpipe_id", "") or "").strip() or slug(world.name, "world")
    tags = _world_prop(world, "synthpipe_tags")
    if tags is None:
        tags = [w for w in slug(world.name, "").split("_") if w and not w.isdigit()]
    else:
        tags = str(tags).split()
    pool_text = str(_world_prop(world, "synthpipe_pool", "") or "")
    pool = {p.upper() for p in pool_text.split()}
    inten = _world_prop(world, "synthpipe_intensity")
    if inten is None:
        inten = 1.0
        if bg is not None and not bg.inputs['Strength'].is_linked:
            inten = float(bg.inputs['Strength'].default_value)
    return EnvInfo(id=wid, name=world.name, world=world, node=node, image=node.image,
                   tags=sorted(set(tags)), pool=pool, intensity=float(inten), source='FILE')


def export_worlds():
    out = []
    for w in bpy.data.worlds:
        if w.users == 0 or not bool(_world_prop(w, "synthpipe_export", True)):
            continue
        info = world_env_info(w)
        if info is not None:
            out.append(info)
    return out


def collect(scene, scope=None, refdb=None):
    """The View of what an export of ``scene`` with ``scope`` would put in the database."""
    scope = set(scene_scope(scene) if scope is None else scope)
    if refdb is None:
        refdb = reference_db(scene_db_path(scene))
    view = View(scene, scope, refdb)
    if 'MATERIALS' in scope:
        for m in file_materials():
            view.materials.append(material_info(m))
    else:
        for d in refdb.materials:
            view.materials.append(MatInfo(d["id"], d["name"] or d["id"], d["kind"], d["tags"],
                                          d["targets"], d["pool"], 'DB',
                                          effects=d.get("effects")))
    view.materials = idsort(view.materials, key=lambda m: m.id)
    if 'MODELS' in scope:
        for o in export_objects(scene):
            view.models.append(ModelInfo(object_db_id(o), o.name,
                                         o.synthpipe.semantic_class.strip(),
                                         sorted(set(names(o.synthpipe.tags))), o.synthpipe.pool,
                                         object_slots(o), 'FILE', o,
                                         supports=models.supports(o)))
    else:
        for d in refdb.models:
            slots = []
            for i, (name, k, v) in enumerate(d["slots"]):
                if k == "tags":
                    slots.append(SlotInfo(i, name, 'TAGS', tags=v.split()))
                elif k == "target":
                    slots.append(SlotInfo(i, name, 'TARGET', target=v))
                else:
                    slots.append(SlotInfo(i, name, 'FIXED', material_id=v))
            view.models.append(ModelInfo(d["id"], d["name"] or d["id"], d["cls"], d["tags"],
                                         d["pool"], slots, 'DB'))
    view.models = idsort(view.models, key=lambda m: m.id)
    if 'ENVIRONMENTS' in scope:
        view.environments = idsort(export_worlds(), key=lambda e: e.id)
    view.dummies = dummy_materials()
    return view


def slot_candidates(view, slot):
    """The materials (MatInfo, database order) that may fill ``slot`` (the compatibility rule)."""
    if slot.kind == 'TAGS':
        want = set(slot.tags)
        return [m for m in view.materials if m.universal and want.intersection(m.tags)]
    if slot.kind == 'TARGET':
        return [m for m in view.materials if m.targeted and slot.target in m.targets]
    if slot.kind == 'FIXED':
        return [m for m in view.materials if m.id == slot.material_id]
    return []


def unfillable_message(slot):
    if slot.kind == 'TAGS':
        return "no universal material has any of the tags %s" % ", ".join(slot.tags)
    return "no targeted material for target '%s'" % slot.target


def duplicates(items, key):
    seen = {}
    for it in items:
        seen.setdefault(key(it), []).append(it)
    return {k: v for k, v in seen.items() if len(v) > 1}


def bad_id(id_):
    return not is_token(id_) or id_.startswith(".")
