# SPDX-License-Identifier: GPL-3.0-or-later
"""Problem finding: pure functions over bpy data, shared by the UI and the exporter.

``collect(scene)`` builds a ``View`` of the database an export would produce
(the file's finished materials, marked objects and worlds; for the kinds left
out of the export scope, the items of the reference database), and
``find_problems(view)`` lists every problem as a ``Problem`` with a severity
('ERROR' stops the export, 'WARNING' does not), a code, and the datablock it
belongs to, so that each panel can show the problems where they are:

| code | severity | where |
| --- | --- | --- |
| SLOT_UNFILLABLE | error | a dummy material (and the objects that use it): no finished material fits (tags: universal with a shared tag; target: targeted listing it); a warning for a dummy on no exported model |
| DUMMY_EMPTY | error | a dummy material with no tags / no target (warning as above) |
| UNIVERSAL_NO_TAGS, TARGETED_NO_TARGETS | error | a finished material |
| TARGET_UNUSED | warning | a targeted material's target that no dummy slot asks for |
| NO_CLASS | error | an exported object without a semantic class |
| DUPLICATE_ID | error | two materials, models or environments with the same database id |
| DUPLICATE_CLASS | error | two scene classes with the same name or id |
| BAD_TOKEN | error | an id, tag, target or class that is not a token |
| NOT_GEOMETRY, NO_SLOTS, EMPTY_SLOT, FIXED_MISSING | error | an exported object (or a part of its model, models.py) |
| NEEDS_UV | error | a part without UVs whose material (or a slot candidate) needs UVs |
| PART_SKIPPED | warning | an object of a model's hierarchy that is not exported (no surface, hidden) |
| SIZE | warning | a model far from the real-world size of its class (or of anything) |
| UNSUPPORTED_NODE | error | a node the renderer does not support (graph.py), by node and material; with allow_unsupported the export drops it and records a `<dropped>` |
| GRAPH_ERROR | error | a node tree that cannot be written (a missing image, an unknown colour space, no surface, a bad palette input) |
| NODE_WARNING | warning | something of a node tree that is ignored |
| ENV_* | error | a world's environment texture |
| DB_* | error/warning | the reference database (unreadable files) |

The reference database (``Scene.synthpipe.db_path``) is read with
xml.etree.ElementTree; files with a DOCTYPE are refused (so no entity is ever
declared or expanded), nothing is fetched.  It is cached by its files' sizes
and modification times.
"""

import os
import re
import time
import xml.etree.ElementTree as ET

import bpy

from . import models, nodes
from .properties import (is_token, material_db_id, material_effects, material_kind, names,
                         object_db_id, slug)

GEOMETRY_TYPES = {'MESH', 'CURVE', 'SURFACE', 'META', 'FONT'}
SCOPES = ('MATERIALS', 'MODELS', 'ENVIRONMENTS')


def idsort(items, key=lambda x: x):
    """Sorted byte-wise by id, the database order."""
    return sorted(items, key=lambda x: key(x).encode("utf-8"))


class Problem:
    __slots__ = ("severity", "code", "id_type", "id_name", "message", "node", "input",
                 "bakeable", "related")

    def __init__(self, severity, code, id_type, id_name, message, node=None, input=None,
                 bakeable=False, related=()):
        self.severity = severity  # 'ERROR' | 'WARNING'
        self.code = code
        self.id_type = id_type    # 'MATERIAL' | 'OBJECT' | 'WORLD' | 'SCENE' | 'DATABASE'
        self.id_name = id_name    # datablock name (or database item id)
        self.message = message
        self.node = node
        self.input = input
        self.bakeable = bakeable
        self.related = tuple(related)  # names of objects concerned as well

    @property
    def where(self):
        kind = {'MATERIAL': "material", 'OBJECT': "object", 'WORLD': "world",
                'SCENE': "scene", 'DATABASE': "database"}[self.id_type]
        return "%s '%s'" % (kind, self.id_name) if self.id_name else kind

    def __str__(self):
        return "%s: %s" % (self.where, self.message)

    def __repr__(self):
        return "Problem(%s, %s, %s)" % (self.severity, self.code, str(self))


# --------------------------------------------------------------------------- safe XML


class XMLRefused(ValueError):
    pass


_DOCTYPE = re.compile(rb"<!DOCTYPE", re.IGNORECASE)


def parse_xml_bytes(data, what="file"):
    """An Element from UTF-8 XML bytes; a DOCTYPE (hence any entity) is refused."""
    if data[:2] in (b"\xff\xfe", b"\xfe\xff") or data[:4] in (b"\x00\x00\xfe\xff",):
        raise XMLRefused("%s: not UTF-8" % what)
    if _DOCTYPE.search(data):
        raise XMLRefused("%s: a DOCTYPE is not allowed" % what)
    try:
        return ET.fromstring(data)
    except ET.ParseError as exc:
        raise XMLRefused("%s: malformed XML: %s" % (what, exc)) from None


def parse_xml_file(path):
    with open(path, "rb") as f:
        data = f.read(64 * 1024 * 1024 + 1)
    if len(data) > 64 * 1024 * 1024:
        raise XMLRefused("%s: larger than 64 MiB" % path)
    return parse_xml_bytes(data, path)


def _tokens(text):
    return sorted(set((text or "").split()))


# --------------------------------------------------------------------------- reference db


class RefDB:
    """What the add-on needs of an existing database folder (read-only)."""

    def __init__(self, path):
        self.path = path
        self.exists = False
        self.errors = []
        self.name = None
        self.classes = {}       # name -> id
        self.class_effects = {}  # name -> effects attribute (None: absent)
        self.meta = []          # (key, value) in file order
        self.materials = []     # dicts: id, name, kind, tags, targets, pool, effects, file, refs
        self.models = []        # dicts: id, class, tags, pool, slots [(name, kind, value)], file, refs
        self.environments = []  # dicts: id, tags, pool, file, refs

    def tags(self):
        return sorted({t for m in self.materials for t in m["tags"]}
                      | {t for mo in self.models for (_, k, v) in mo["slots"] if k == "tags"
                         for t in v.split()})

    def targets(self):
        return sorted({t for m in self.materials for t in m["targets"]}
                      | {v for mo in self.models for (_, k, v) in mo["slots"] if k == "target"})

    def model_tags(self):
        return sorted({t for mo in self.models for t in mo["tags"]})


def _item_files(root, folder):
    d = os.path.join(root, folder)
    try:
        entries = sorted(os.listdir(d))
    except OSError:
        return []
    return [os.path.join(folder, e) for e in entries
            if e.endswith(".xml") and not e.startswith(".")
            and os.path.isfile(os.path.join(d, e))]


def _signature(root):
    sig = []
    for rel in ["database.xml"] + [f for d in ("materials", "models", "environments")
                                   for f in _item_files(root, d)]:
        try:
            st = os.stat(os.path.join(root, rel))
            sig.append((rel, st.st_size, st.st_mtime_ns, st.st_ino))
        except OSError:
            pass
    return tuple(sig)


def read_db(path):
    """Read a database folder into a RefDB (no caching)."""
    db = RefDB(path)
    if not path or not os.path.isdir(path):
        return db
    db.exists = os.path.isfile(os.path.join(path, "database.xml"))
    if db.exists:
        try:
            root = parse_xml_file(os.path.join(path, "database.xml"))
            db.name = root.get("name")
            for el in root:
                if el.tag == "class":
                    try:
                        db.classes[el.get("name")] = int(el.get("id"))
                        db.class_effects[el.get("name")] = el.get("effects")
                    except (TypeError, ValueError):
                        db.errors.append("database.xml: bad class id")
                elif el.tag == "meta":
                    db.meta.append((el.get("key", ""), el.get("value", "")))
        except (OSError, XMLRefused) as exc:
            db.errors.append(str(exc))
    for rel in _item_files(path, "materials"):
        try:
            el = parse_xml_file(os.path.join(path, rel))
        except (OSError, XMLRefused) as exc:
            db.errors.append(str(exc))
            continue
        if el.tag != "material":
            continue
        refs = [t.get("file") for t in el.iter() if t.tag in ("texture", "image")
                and t.get("file")]
        fx = el.find("effects")
        db.materials.append(dict(id=el.get("id", ""), name=el.get("name"),
                                 kind=el.get("kind", "fixed"), tags=_tokens(el.get("tags")),
                                 targets=_tokens(el.get("targets")), pool=el.get("pool"),
                                 effects=fx.get("accept", "") if fx is not None else None,
                                 file=rel, refs=refs))
    for rel in _item_files(path, "models"):
        try:
            el = parse_xml_file(os.path.join(path, rel))
        except (OSError, XMLRefused) as exc:
            db.errors.append(str(exc))
            continue
        if el.tag != "model":
            continue
        slots = []
        for s in el.iter("slot"):
            for k in ("tags", "target", "material"):
                if s.get(k) is not None:
                    slots.append((s.get("name", ""), k, s.get(k)))
                    break
        refs = [m.get("file") for m in el.iter("mesh") if m.get("file")]
        db.models.append(dict(id=el.get("id", ""), name=el.get("name"), cls=el.get("class", ""),
                              tags=_tokens(el.get("tags")), pool=el.get("pool"), slots=slots,
                              file=rel, refs=refs))
    for rel in _item_files(path, "environments"):
        try:
            el = parse_xml_file(os.path.join(path, rel))
        except (OSError, XMLRefused) as exc:
            db.errors.append(str(exc))
            continue
        if el.tag != "environment":
            continue
        db.environments.append(dict(id=el.get("id", ""), tags=_tokens(el.get("tags")),
                                    pool=el.get("pool"), file=rel,
                                    refs=[el.get("file")] if el.get("file") else []))
    return db


_cache = {}


def reference_db(path):
    """read_db(path), cached by the files' sizes and times (re-checked once a second)."""
    if not path:
        return RefDB(path)
    path = os.path.abspath(path)
    now = time.monotonic()
    hit = _cache.get(path)
    if hit is not None and now - hit[0] < 1.0:
        return hit[2]
    sig = _signature(path) if os.path.isdir(path) else ()
    if hit is not None and hit[1] == sig:
        _cache[path] = (now, sig, hit[2])
        return hit[2]
    db = read_db(path)
    _cache[path] = (now, sig, db)
    return db


def scene_db_path(scene):
    p = scene.synthpipe.db_path
    return bpy.path.abspath(p) if p else ""


# --------------------------------------------------------------------------- suggestions


def suggestions(kind, context):
    """Sorted suggestions: 'tags', 'targets', 'model_tags' or 'classes' used in the
    file and in the reference database."""
    scene = getattr(context, "scene", None) or bpy.context.scene
    out = set()
    if kind in ("tags", "targets"):
        for m in bpy.data.materials:
            p = getattr(m, "synthpipe", None)
            if p is None:
                continue
            if kind == "tags":
                out.update(names(p.tags))
                out.update(names(p.dummy_tags))
            else:
                out.update(names(p.targets))
                if p.dummy_target.strip():
                    out.add(p.dummy_target.strip())
    elif kind == "model_tags":
        for o in bpy.data.objects:
            out.update(names(o.synthpipe.tags))
    elif kind == "classes":
        if scene is not None:
            out.update(c.name.strip() for c in scene.synthpipe.classes if c.name.strip())
        for o in bpy.data.objects:
            if o.synthpipe.semantic_class.strip():
                out.add(o.synthpipe.semantic_class.strip())
    if scene is not None:
        db = reference_db(scene_db_path(scene))
        if kind == "tags":
            out.update(db.tags())
        elif kind == "targets":
            out.update(db.targets())
        elif kind == "model_tags":
            out.update(db.model_tags())
        elif kind == "classes":
            out.update(db.classes)
    return sorted(s for s in out if s)


# --------------------------------------------------------------------------- the view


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
            from . import models as _models
            view.models.append(ModelInfo(object_db_id(o), o.name,
                                         o.synthpipe.semantic_class.strip(),
                                         sorted(set(names(o.synthpipe.tags))), o.synthpipe.pool,
                                         object_slots(o), 'FILE', o,
                                         supports=_models.supports(o)))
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


def _unfillable_message(slot):
    if slot.kind == 'TAGS':
        return "no universal material has any of the tags %s" % ", ".join(slot.tags)
    return "no targeted material for target '%s'" % slot.target


def _duplicates(items, key):
    seen = {}
    for it in items:
        seen.setdefault(key(it), []).append(it)
    return {k: v for k, v in seen.items() if len(v) > 1}


def _bad_id(id_):
    return not is_token(id_) or id_.startswith(".")


def find_problems(view, analyze_nodes=True):
    """Every problem of the view, in a stable order (materials, dummies, objects, worlds, scene)."""
    P = []
    add = P.append
    # ----- finished materials
    file_mats = [m for m in view.materials if m.source == 'FILE']
    for mid, group in sorted(_duplicates(file_mats, lambda m: m.id).items()):
        for m in group:
            add(Problem('ERROR', 'DUPLICATE_ID', 'MATERIAL', m.name,
                        "database id '%s' is also used by material%s %s" % (
                            mid, "s" if len(group) > 2 else "",
                            ", ".join("'%s'" % o.name for o in group if o is not m))))
    used_targets = set()
    for mo in view.models:
        for s in mo.slots:
            if s.kind == 'TARGET' and s.target:
                used_targets.add(s.target)
    for m in file_mats:
        if _bad_id(m.id):
            add(Problem('ERROR', 'BAD_TOKEN', 'MATERIAL', m.name,
                        "database id '%s' is not a token (letters, digits, '_', '.', '-'; not "
                        "starting with '.')" % m.id))
        mat = m.material
        p = mat.synthpipe
        if p.universal and not m.tags:
            add(Problem('ERROR', 'UNIVERSAL_NO_TAGS', 'MATERIAL', m.name,
                        "universal material without tags: add a tag or clear Universal"))
        if p.targeted and not m.targets:
            add(Problem('ERROR', 'TARGETED_NO_TARGETS', 'MATERIAL', m.name,
                        "targeted material without targets: add a target or clear Targeted"))
        for t in m.tags + m.targets:
            if not is_token(t):
                add(Problem('ERROR', 'BAD_TOKEN', 'MATERIAL', m.name,
                            "'%s' is not a token (letters, digits, '_', '.', '-', no spaces)" % t))
        for t in m.targets:
            if t not in used_targets:
                add(Problem('WARNING', 'TARGET_UNUSED', 'MATERIAL', m.name,
                            "target '%s': no dummy slot of any model asks for it" % t))
        if analyze_nodes:
            ex = nodes.material_export(mat)
            view.analyses[mat.name] = ex
            for i in ex.issues:
                code = getattr(i, "code", None)
                if i.severity != 'ERROR':
                    code = 'NODE_WARNING'
                elif ex.kind == 'PLAIN' or code == 'UNSUPPORTED':
                    code = 'UNSUPPORTED_NODE'
                else:
                    code = 'GRAPH_ERROR'
                add(Problem(i.severity, code, 'MATERIAL', m.name,
                            ("node '%s': " % i.node if i.node and i.node not in i.message else "")
                            + i.message, node=i.node, input=i.input, bakeable=i.bakeable))
    # ----- dummy materials (the slots they define)
    users = {}
    for mo in view.models:
        if mo.obj is None:
            continue
        for s in mo.slots:
            if s.material is not None and s.kind in ('TAGS', 'TARGET'):
                users.setdefault(s.material.name, []).append(mo.obj.name)
    # a dummy is an error where it is a slot of an exported model, else a warning
    for mat in view.dummies:
        s = dummy_slot(mat)
        objs = sorted(set(users.get(mat.name, [])))
        dsev = 'ERROR' if objs and 'MODELS' in view.scope else 'WARNING'
        used_by = (" (used by %s)" % ", ".join(objs)) if objs else ""
        if s.kind == 'TAGS' and not s.tags:
            add(Problem(dsev, 'DUMMY_EMPTY', 'MATERIAL', mat.name,
                        "dummy placeholder without tags%s" % used_by, related=objs))
            continue
        if s.kind == 'TARGET' and not s.target:
            add(Problem(dsev, 'DUMMY_EMPTY', 'MATERIAL', mat.name,
                        "dummy placeholder without a target%s" % used_by, related=objs))
            continue
        bad = [t for t in (s.tags if s.kind == 'TAGS' else [s.target]) if not is_token(t)]
        for t in bad:
            add(Problem(dsev, 'BAD_TOKEN', 'MATERIAL', mat.name,
                        "'%s' is not a token (letters, digits, '_', '.', '-', no spaces)" % t))
        if not slot_candidates(view, s):
            add(Problem(dsev, 'SLOT_UNFILLABLE', 'MATERIAL', mat.name,
                        "dummy slot: %s%s" % (_unfillable_message(s), used_by), related=objs))
    # ----- models
    file_models = [m for m in view.models if m.source == 'FILE']
    for mid, group in sorted(_duplicates(file_models, lambda m: m.id).items()):
        for m in group:
            add(Problem('ERROR', 'DUPLICATE_ID', 'OBJECT', m.name,
                        "database id '%s' is also used by object%s %s" % (
                            mid, "s" if len(group) > 2 else "",
                            ", ".join("'%s'" % o.name for o in group if o is not m))))
    mat_ids = {m.id for m in view.materials}
    for mo in file_models:
        o = mo.obj
        if _bad_id(mo.id):
            add(Problem('ERROR', 'BAD_TOKEN', 'OBJECT', mo.name,
                        "database id '%s' is not a token" % mo.id))
        if not mo.cls:
            add(Problem('ERROR', 'NO_CLASS', 'OBJECT', mo.name,
                        "exported object without a semantic class"))
        elif not is_token(mo.cls):
            add(Problem('ERROR', 'BAD_TOKEN', 'OBJECT', mo.name,
                        "class '%s' is not a token" % mo.cls))
        for t in mo.tags:
            if not is_token(t):
                add(Problem('ERROR', 'BAD_TOKEN', 'OBJECT', mo.name,
                            "model tag '%s' is not a token" % t))
        if not mo.slots:
            add(Problem('ERROR', 'NO_SLOTS', 'OBJECT', mo.name,
                        "no material slots: a model needs at least one (a dummy material)"))
        for s in mo.slots:
            if s.kind == 'EMPTY' and models.is_lone(o):  # parts: models.model_problems
                add(Problem('ERROR', 'EMPTY_SLOT', 'OBJECT', mo.name,
                            "material slot %d is empty" % s.index))
            elif s.kind == 'FIXED' and s.material_id not in mat_ids:
                add(Problem('ERROR', 'FIXED_MISSING', 'OBJECT', mo.name,
                            "material slot %d: material '%s' (id '%s') is not in the exported "
                            "database" % (s.index, s.material.name if s.material else "",
                                          s.material_id)))
    # what the models are made of: parts, their slots, UVs, sizes (models.py)
    P.extend(models.model_problems(view))
    # database models kept by a partial export: their slots must still be fillable
    for mo in view.models:
        if mo.source != 'DB':
            continue
        for s in mo.slots:
            if s.kind in ('TAGS', 'TARGET') and not slot_candidates(view, s):
                add(Problem('ERROR', 'SLOT_UNFILLABLE', 'DATABASE', mo.id,
                            "slot '%s': %s" % (s.name, _unfillable_message(s))))
            elif s.kind == 'FIXED' and s.material_id not in mat_ids:
                add(Problem('ERROR', 'FIXED_MISSING', 'DATABASE', mo.id,
                            "slot '%s': there is no material '%s'" % (s.name, s.material_id)))
    # ----- environments
    for eid, group in sorted(_duplicates(view.environments, lambda e: e.id).items()):
        for e in group:
            add(Problem('ERROR', 'DUPLICATE_ID', 'WORLD', e.name,
                        "environment id '%s' is also used by world %s" % (
                            eid, ", ".join("'%s'" % o.name for o in group if o is not e))))
    for e in view.environments:
        if _bad_id(e.id):
            add(Problem('ERROR', 'BAD_TOKEN', 'WORLD', e.name,
                        "environment id '%s' is not a token" % e.id))
        for t in e.tags:
            if not is_token(t):
                add(Problem('ERROR', 'BAD_TOKEN', 'WORLD', e.name, "tag '%s' is not a token" % t))
        bad_pool = [p for p in e.pool if p not in ('TRAIN', 'VAL', 'TEST')]
        if bad_pool:
            add(Problem('ERROR', 'ENV_POOL', 'WORLD', e.name,
                        "synthpipe_pool: unknown pools %s (train, val, test)"
                        % ", ".join(p.lower() for p in bad_pool)))
        if e.image is None:
            add(Problem('ERROR', 'ENV_NO_IMAGE', 'WORLD', e.name,
                        "Environment Texture node '%s' has no image" % e.node.name))
        elif e.image.packed_file is None and (e.image.source != 'FILE' or not os.path.isfile(
                nodes.image_path(e.image))):
            add(Problem('ERROR', 'ENV_FILE_MISSING', 'WORLD', e.name,
                        "the file of environment image '%s' does not exist (save or pack it)"
                        % e.image.name))
        else:
            ext = _image_extension(e.image)
            if ext not in (".exr", ".hdr"):
                add(Problem('ERROR', 'ENV_NOT_HDR', 'WORLD', e.name,
                            "environment image '%s' must be an OpenEXR (.exr) or Radiance HDR "
                            "(.hdr) image" % e.image.name))
        if not e.intensity > 0.0:
            add(Problem('ERROR', 'ENV_INTENSITY', 'WORLD', e.name,
                        "intensity %g: must be > 0 (Background Strength or synthpipe_intensity)"
                        % e.intensity))
    # ----- scene classes
    cls = [(c.name.strip(), c.class_id) for c in view.scene.synthpipe.classes]
    for name, group in sorted(_duplicates(cls, lambda c: c[0]).items()):
        add(Problem('ERROR', 'DUPLICATE_CLASS', 'SCENE', None,
                    "class '%s' is declared %d times" % (name, len(group))))
    for cid, group in sorted(_duplicates(cls, lambda c: c[1]).items()):
        add(Problem('ERROR', 'DUPLICATE_CLASS', 'SCENE', None,
                    "class id %d is used by %s" % (cid, ", ".join("'%s'" % c[0] for c in group))))
    for name, _ in cls:
        if not is_token(name):
            add(Problem('ERROR', 'BAD_TOKEN', 'SCENE', None,
                        "class name '%s' is not a token" % name))
    for err in view.refdb.errors:
        add(Problem('WARNING', 'DB_UNREADABLE', 'DATABASE', None, err))
    return P


def _image_extension(image):
    path = image.filepath_raw or image.filepath or ""
    ext = os.path.splitext(path)[1].lower()
    if not ext and image.packed_file is not None:
        ext = {'OPEN_EXR': ".exr", 'HDR': ".hdr"}.get(image.file_format, "")
    return ext


def problems(scene, scope=None, refdb=None):
    """find_problems(collect(scene, scope, refdb))."""
    return find_problems(collect(scene, scope, refdb))


def problems_of_material(probs, mat):
    return [p for p in probs if p.id_type == 'MATERIAL' and p.id_name == mat.name]


def problems_of_object(probs, obj):
    mats = {ms.material.name for ms in obj.material_slots if ms.material is not None}
    return [p for p in probs
            if (p.id_type == 'OBJECT' and p.id_name == obj.name)
            or (p.id_type == 'MATERIAL' and p.id_name in mats
                and (p.code in ('SLOT_UNFILLABLE', 'DUMMY_EMPTY') or obj.name in p.related))]


def errors(probs):
    return [p for p in probs if p.severity == 'ERROR']
