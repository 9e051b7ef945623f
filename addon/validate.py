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

import bpy

from . import models, nodes
from .properties import is_token, names
from .dbview import bad_id, collect, dummy_slot, duplicates, slot_candidates, unfillable_message
from .reference import reference_db, scene_db_path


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


def find_problems(view, analyze_nodes=True):
    """Every problem of the view, in a stable order (materials, dummies, objects, worlds, scene)."""
    P = []
    add = P.append
    # ----- finished materials
    file_mats = [m for m in view.materials if m.source == 'FILE']
    for mid, group in sorted(duplicates(file_mats, lambda m: m.id).items()):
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
        if bad_id(m.id):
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
                        "dummy slot: %s%s" % (unfillable_message(s), used_by), related=objs))
    # ----- models
    file_models = [m for m in view.models if m.source == 'FILE']
    for mid, group in sorted(duplicates(file_models, lambda m: m.id).items()):
        for m in group:
            add(Problem('ERROR', 'DUPLICATE_ID', 'OBJECT', m.name,
                        "database id '%s' is also used by object%s %s" % (
                            mid, "s" if len(group) > 2 else "",
                            ", ".join("'%s'" % o.name for o in group if o is not m))))
    mat_ids = {m.id for m in view.materials}
    for mo in file_models:
        o = mo.obj
        if bad_id(mo.id):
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
                            "slot '%s': %s" % (s.name, unfillable_message(s))))
            elif s.kind == 'FIXED' and s.material_id not in mat_ids:
                add(Problem('ERROR', 'FIXED_MISSING', 'DATABASE', mo.id,
                            "slot '%s': there is no material '%s'" % (s.name, s.material_id)))
    # ----- environments
    for eid, group in sorted(duplicates(view.environments, lambda e: e.id).items()):
        for e in group:
            add(Problem('ERROR', 'DUPLICATE_ID', 'WORLD', e.name,
                        "environment id '%s' is also used by world %s" % (
                            eid, ", ".join("'%s'" % o.name for o in group if o is not e))))
    for e in view.environments:
        if bad_id(e.id):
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
    for name, group in sorted(duplicates(cls, lambda c: c[0]).items()):
        add(Problem('ERROR', 'DUPLICATE_CLASS', 'SCENE', None,
                    "class '%s' is declared %d times" % (name, len(group))))
    for cid, group in sorted(duplicates(cls, lambda c: c[1]).items()):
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
