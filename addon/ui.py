# SPDX-License-Identifier: GPL-3.0-or-later
"""Panels: Material (the material stage and dummy placeholders), Object (models), Scene
(database, classes, export).  Problems (validate.py) are shown in the panel of the
datablock they belong to."""

import bpy
from bpy.props import EnumProperty, IntProperty, StringProperty

from . import dbview, nodes, reference, validate
from .properties import material_db_id, material_kind, object_db_id

# which collection a tag operator edits: (ID kind, collection, active index)
LISTS = {
    'MATERIAL_TAGS': ('MATERIAL', "tags", "tags_index"),
    'MATERIAL_TARGETS': ('MATERIAL', "targets", "targets_index"),
    'DUMMY_TAGS': ('MATERIAL', "dummy_tags", "dummy_tags_index"),
    'OBJECT_TAGS': ('OBJECT', "tags", "tags_index"),
}
_LIST_ITEMS = tuple((k, k.replace("_", " ").title(), "") for k in LISTS)


def _owner(context, which, id_name=""):
    kind = LISTS[which][0]
    if kind == 'MATERIAL':
        if id_name:
            return bpy.data.materials.get(id_name)
        return getattr(context, "material", None)
    if id_name:
        return bpy.data.objects.get(id_name)
    return getattr(context, "object", None)


def _suggest_kind(which):
    return {'MATERIAL_TARGETS': "targets", 'OBJECT_TAGS': "model_tags"}.get(which, "tags")


def _op_search(self, context, edit_text):
    needle = (edit_text or "").lower()
    return [s for s in validate.suggestions(_suggest_kind(self.which), context)
            if needle in s.lower()]


class SYNTHPIPE_OT_tag_add(bpy.types.Operator):
    """Add a tag or target (suggestions: those used in this file and in the database)"""
    bl_idname = "synthpipe.tag_add"
    bl_label = "Add"
    bl_options = {'REGISTER', 'UNDO'}

    which: EnumProperty(name="List", items=_LIST_ITEMS)
    name: StringProperty(name="Name", search=_op_search, search_options={'SUGGESTION', 'SORT'})
    id_name: StringProperty(name="Datablock", description="Material or object (empty: active)",
                            options={'HIDDEN'})

    def invoke(self, context, event):
        self.name = ""
        return context.window_manager.invoke_props_dialog(self)

    def draw(self, context):
        self.layout.prop(self, "name", text="")

    def execute(self, context):
        owner = _owner(context, self.which, self.id_name)
        if owner is None:
            self.report({'ERROR'}, "nothing to add to")
            return {'CANCELLED'}
        _, coll, index = LISTS[self.which]
        items = getattr(owner.synthpipe, coll)
        name = self.name.strip()
        if name and name in {i.name for i in items}:
            setattr(owner.synthpipe, index, [i.name for i in items].index(name))
            return {'FINISHED'}
        item = items.add()
        item.name = name
        setattr(owner.synthpipe, index, len(items) - 1)
        return {'FINISHED'}


class SYNTHPIPE_OT_tag_remove(bpy.types.Operator):
    """Remove the active tag or target"""
    bl_idname = "synthpipe.tag_remove"
    bl_label = "Remove"
    bl_options = {'REGISTER', 'UNDO'}

    which: EnumProperty(name="List", items=_LIST_ITEMS)
    index: IntProperty(name="Index", default=-1, description="Item (-1: the active one)")
    id_name: StringProperty(name="Datablock", options={'HIDDEN'})

    def execute(self, context):
        owner = _owner(context, self.which, self.id_name)
        if owner is None:
            return {'CANCELLED'}
        _, coll, index = LISTS[self.which]
        items = getattr(owner.synthpipe, coll)
        i = self.index if self.index >= 0 else getattr(owner.synthpipe, index)
        if not 0 <= i < len(items):
            return {'CANCELLED'}
        items.remove(i)
        setattr(owner.synthpipe, index, max(0, min(i, len(items) - 1)))
        return {'FINISHED'}


class SYNTHPIPE_OT_class_add(bpy.types.Operator):
    """Declare a semantic class for database.xml (next free id)"""
    bl_idname = "synthpipe.class_add"
    bl_label = "Add Class"
    bl_options = {'REGISTER', 'UNDO'}

    name: StringProperty(name="Class")

    def execute(self, context):
        sp = context.scene.synthpipe
        next_id = max([c.class_id for c in sp.classes] + [0]) + 1
        item = sp.classes.add()
        item.name = self.name.strip()
        item.class_id = next_id
        sp.classes_index = len(sp.classes) - 1
        return {'FINISHED'}


class SYNTHPIPE_OT_class_remove(bpy.types.Operator):
    """Remove the active class"""
    bl_idname = "synthpipe.class_remove"
    bl_label = "Remove Class"
    bl_options = {'REGISTER', 'UNDO'}

    def execute(self, context):
        sp = context.scene.synthpipe
        i = sp.classes_index
        if not 0 <= i < len(sp.classes):
            return {'CANCELLED'}
        sp.classes.remove(i)
        sp.classes_index = max(0, min(i, len(sp.classes) - 1))
        return {'FINISHED'}


class SYNTHPIPE_OT_classes_from_models(bpy.types.Operator):
    """Declare every class used by an exported object that is not declared yet"""
    bl_idname = "synthpipe.classes_from_models"
    bl_label = "Add Used Classes"
    bl_options = {'REGISTER', 'UNDO'}

    def execute(self, context):
        sp = context.scene.synthpipe
        have = {c.name for c in sp.classes}
        db = reference.reference_db(reference.scene_db_path(context.scene))
        for name in sorted({o.synthpipe.semantic_class.strip()
                            for o in dbview.export_objects(context.scene)} - have - {""}):
            item = sp.classes.add()
            item.name = name
            taken = {c.class_id for c in sp.classes if c is not item}
            cid = db.classes.get(name)
            if cid is None or cid in taken:
                cid = max(list(taken) + [0]) + 1
            item.class_id = cid
        return {'FINISHED'}


def _value_rgb_items(self, context):
    mat = bpy.data.materials.get(self.material) if self.material else \
        getattr(context, "material", None)
    items = []
    if mat is not None and mat.node_tree is not None:
        taken = {e.node for e in mat.synthpipe.exposed}
        for n in sorted(mat.node_tree.nodes, key=lambda n: n.name):
            if n.type in ('VALUE', 'RGB') and n.name not in taken:
                items.append((n.name, n.name, "%s node '%s'" % (n.bl_label, n.name)))
    _value_rgb_items.cache = items or [("", "(no Value or RGB node left)", "")]
    return _value_rgb_items.cache


class SYNTHPIPE_OT_expose_add(bpy.types.Operator):
    """Expose a Value or RGB node of the material as a named input a scenario or a palette can set"""
    bl_idname = "synthpipe.expose_add"
    bl_label = "Expose Node"
    bl_options = {'REGISTER', 'UNDO'}
    bl_property = "node"

    material: StringProperty(name="Material", options={'HIDDEN'})
    node: EnumProperty(name="Node", items=_value_rgb_items)

    def invoke(self, context, event):
        context.window_manager.invoke_search_popup(self)
        return {'RUNNING_MODAL'}

    def execute(self, context):
        mat = bpy.data.materials.get(self.material) if self.material else \
            getattr(context, "material", None)
        if mat is None or not self.node:
            return {'CANCELLED'}
        item = mat.synthpipe.exposed.add()
        item.node = self.node
        mat.synthpipe.exposed_index = len(mat.synthpipe.exposed) - 1
        return {'FINISHED'}


class SYNTHPIPE_OT_expose_remove(bpy.types.Operator):
    """Stop exposing the active input"""
    bl_idname = "synthpipe.expose_remove"
    bl_label = "Remove Exposed Input"
    bl_options = {'REGISTER', 'UNDO'}

    material: StringProperty(name="Material", options={'HIDDEN'})

    def execute(self, context):
        mat = bpy.data.materials.get(self.material) if self.material else \
            getattr(context, "material", None)
        if mat is None:
            return {'CANCELLED'}
        p = mat.synthpipe
        i = p.exposed_index
        if not 0 <= i < len(p.exposed):
            return {'CANCELLED'}
        p.exposed.remove(i)
        p.exposed_index = max(0, min(i, len(p.exposed) - 1))
        return {'FINISHED'}


class SYNTHPIPE_UL_exposed(bpy.types.UIList):
    """Exposed Value / RGB nodes: node, input name, range."""

    def draw_item(self, context, layout, data, item, icon, active_data, active_propname, index):
        row = layout.row(align=True)
        mat = data.id_data
        ok = mat.node_tree is not None and item.node in mat.node_tree.nodes
        row.label(text=item.node, icon='NODE' if ok else 'ERROR')
        row.prop(item, "name", text="", emboss=True)
        row.prop(item, "use_range", text="", icon='ARROW_LEFTRIGHT')
        if item.use_range:
            row.prop(item, "min", text="")
            row.prop(item, "max", text="")


def _exposed(layout, mat):
    """The material's exposed inputs (docs/artist-guide.md#randomisable-materials)."""
    from . import graph
    box = layout.box()
    box.label(text="Exposed inputs (scenarios and palettes may set them)")
    row = box.row()
    row.template_list("SYNTHPIPE_UL_exposed", "", mat.synthpipe, "exposed", mat.synthpipe,
                      "exposed_index", rows=2)
    col = row.column(align=True)
    col.operator("synthpipe.expose_add", text="", icon='ADD').material = mat.name
    col.operator("synthpipe.expose_remove", text="", icon='REMOVE').material = mat.name
    try:
        g = graph.build(mat) if mat.use_nodes and mat.node_tree is not None else None
    except Exception:  # never break drawing
        g = None
    if g is not None and g.exposes:
        box.label(text="Exported: " + ", ".join(
            "%s (%s%s)" % (e.name, e.type, ", palette" if e.palette else "")
            for e in g.exposes), icon='CHECKMARK')
    box.prop(mat.synthpipe, "palette_input", icon='COLOR')


class SYNTHPIPE_UL_tags(bpy.types.UIList):
    """A list of tags or targets, edited in place (with suggestions)."""

    def draw_item(self, context, layout, data, item, icon, active_data, active_propname, index):
        layout.prop(item, "name", text="", emboss=False, icon='BOOKMARKS')


class SYNTHPIPE_UL_classes(bpy.types.UIList):
    def draw_item(self, context, layout, data, item, icon, active_data, active_propname, index):
        row = layout.row(align=True)
        row.prop(item, "name", text="", emboss=False)
        row.prop(item, "class_id", text="")
        row.prop(item, "effects")   # the item names: dirt, rust, ...


def _tag_list(layout, owner, which, label):
    _, coll, index = LISTS[which]
    layout.label(text=label)
    row = layout.row()
    row.template_list("SYNTHPIPE_UL_tags", which, owner.synthpipe, coll, owner.synthpipe, index,
                      rows=2)
    col = row.column(align=True)
    op = col.operator("synthpipe.tag_add", text="", icon='ADD')
    op.which = which
    op.id_name = owner.name
    op = col.operator("synthpipe.tag_remove", text="", icon='REMOVE')
    op.which = which
    op.id_name = owner.name


def _effects(layout, props):
    """The material's effect acceptance (docs/format-database.md#effect-acceptance)."""
    box = layout.box()
    box.prop(props, "effects_own")
    row = box.row(align=True)
    if props.effects_own:
        row.label(text="Accepts" if props.effects else "Accepts (none)")
        row.prop(props, "effects", expand=True)
    else:
        row.label(text="Effects: those of the model's class", icon='INFO')


def _pool(layout, props):
    row = layout.row(align=True)
    row.label(text="Pool" if props.pool else "Pool (all)")
    row.prop(props, "pool", expand=True)


def _draw_problems(layout, probs, bake_material=None):
    if not probs:
        return
    box = layout.box()
    for p in probs:
        icon = 'ERROR' if p.severity == 'ERROR' else 'INFO'
        row = box.row()
        row.alert = p.severity == 'ERROR'
        row.label(text=p.message, icon=icon)
        if bake_material is not None and p.bakeable:
            param = nodes.param_of_input(p.input) if p.input else None
            op = row.operator("synthpipe.bake_unsupported", text="Bake", icon='RENDER_STILL')
            op.material = bake_material.name
            op.param = param or ""
            op.node = p.node if param is None and p.node else ""


def _problems(context):
    try:
        return validate.problems(context.scene)
    except Exception as exc:  # never break drawing
        return [validate.Problem('ERROR', 'INTERNAL', 'SCENE', None,
                                 "validation failed: %s" % exc)]


class SYNTHPIPE_PT_material(bpy.types.Panel):
    bl_label = "synthpipe"
    bl_idname = "SYNTHPIPE_PT_material"
    bl_space_type = 'PROPERTIES'
    bl_region_type = 'WINDOW'
    bl_context = "material"

    @classmethod
    def poll(cls, context):
        mat = getattr(context, "material", None)
        return mat is not None and not mat.is_grease_pencil

    def draw(self, context):
        layout = self.layout
        mat = context.material
        p = mat.synthpipe
        layout.prop(p, "role", expand=True)
        probs = validate.problems_of_material(_problems(context), mat)
        if p.role == 'FINISHED':
            row = layout.row(align=True)
            row.prop(p, "universal", toggle=True)
            row.prop(p, "targeted", toggle=True)
            layout.label(text="Kind: %s    id: %s" % (material_kind(mat), material_db_id(mat)))
            if p.universal:
                _tag_list(layout, mat, 'MATERIAL_TAGS', "Tags (fills dummy slots sharing a tag)")
            if p.targeted:
                _tag_list(layout, mat, 'MATERIAL_TARGETS', "Targets (fills dummy slots of these)")
            _pool(layout, p)
            _effects(layout, p)
            _exposed(layout, mat)
            from . import preview
            if preview.reads_object_random(mat):
                box = layout.box()
                box.label(text="Reads Object Info Random: a value per object and sample",
                          icon='INFO')
                box.label(text="scenario <random> (Randomizer check: Random)")
                sc = context.scene.synthpipe
                row = box.row(align=True)
                row.prop(sc, "preview_random", text="Random")
                if sc.preview_random == 'FIXED':
                    row.prop(sc, "preview_random_value", text="")
            layout.prop(p, "db_id")
            _draw_problems(layout, probs, bake_material=mat)
            if any(x.bakeable for x in probs):
                layout.operator("synthpipe.bake_unsupported", text="Bake All Unsupported Inputs",
                                icon='RENDER_STILL').material = mat.name
        else:
            layout.prop(p, "dummy_kind", expand=True)
            if p.dummy_kind == 'TAGS':
                _tag_list(layout, mat, 'DUMMY_TAGS', "Slot tags (any universal material with one)")
            else:
                layout.prop(p, "dummy_target")
            view = dbview.collect(context.scene)
            cands = dbview.slot_candidates(view, dbview.dummy_slot(mat))
            if cands:
                text = ", ".join(c.id for c in cands[:6]) + (" ..." if len(cands) > 6 else "")
                layout.label(text="%d candidates: %s" % (len(cands), text), icon='CHECKMARK')
            _draw_problems(layout, probs)


class SYNTHPIPE_PT_object(bpy.types.Panel):
    bl_label = "synthpipe"
    bl_idname = "SYNTHPIPE_PT_object"
    bl_space_type = 'PROPERTIES'
    bl_region_type = 'WINDOW'
    bl_context = "object"

    @classmethod
    def poll(cls, context):
        return getattr(context, "object", None) is not None

    def draw_header(self, context):
        self.layout.prop(context.object.synthpipe, "export", text="")

    def draw(self, context):
        layout = self.layout
        obj = context.object
        p = obj.synthpipe
        if obj.type == 'EMPTY' and not p.export:
            # a support surface of the model it is below (addon/supports.py)
            layout.prop(p, "support")
            if p.support:
                layout.prop(p, "db_id", text="Surface name")
                layout.label(text="The empty's X-Y square (display size) at its height",
                             icon='INFO')
        layout.operator("synthpipe.prepare_model", icon='OBJECT_ORIGIN')
        layout.prop(p, "export")
        col = layout.column()
        col.enabled = p.export
        col.prop(p, "semantic_class")
        col.prop(p, "db_id")
        col.label(text="id: %s" % object_db_id(obj))
        _tag_list(col, obj, 'OBJECT_TAGS', "Model tags")
        _pool(col, p)
        if not p.export:
            return
        box = col.box()
        from . import models
        ps, skipped = models.parts(obj)
        if not (len(ps) == 1 and ps[0].obj == obj):
            box.label(text="Model of %d parts%s" % (len(ps), (", %d not exported" % len(skipped))
                                                     if skipped else ""), icon='OUTLINER')
        box.label(text="Support surfaces")
        for name, lo, hi, z in models.supports(obj):
            box.label(text="%s: %.3g..%.3g x %.3g..%.3g at z %.3g" % (name, lo[0], hi[0], lo[1],
                                                                      hi[1], z), icon='MESH_PLANE')
        box.operator("synthpipe.add_support", icon='ADD')
        box.label(text="Slots")
        view = dbview.collect(context.scene)
        for s in dbview.object_slots(obj):
            if s.kind == 'EMPTY':
                box.label(text="%d %s: empty" % (s.index, s.name), icon='ERROR')
                continue
            if s.kind == 'FIXED':
                desc = "fixed: %s" % s.material_id
            elif s.kind == 'TAGS':
                desc = "tags: %s" % (" ".join(s.tags) or "-")
            else:
                desc = "target: %s" % (s.target or "-")
            n = len(dbview.slot_candidates(view, s))
            box.label(text="%d %s: %s (%d candidates)" % (s.index, s.name, desc, n),
                      icon='CHECKMARK' if n else 'ERROR')
        _draw_problems(col, validate.problems_of_object(_problems(context), obj))


class SYNTHPIPE_PT_scene(bpy.types.Panel):
    bl_label = "synthpipe Database"
    bl_idname = "SYNTHPIPE_PT_scene"
    bl_space_type = 'PROPERTIES'
    bl_region_type = 'WINDOW'
    bl_context = "scene"

    def draw(self, context):
        layout = self.layout
        sp = context.scene.synthpipe
        layout.prop(sp, "db_path")
        layout.prop(sp, "db_name")
        db = reference.reference_db(reference.scene_db_path(context.scene))
        if db.exists:
            layout.label(text="%d materials, %d models, %d environments, %d classes" % (
                len(db.materials), len(db.models), len(db.environments), len(db.classes)),
                icon='FILE_FOLDER')
        layout.label(text="Classes")
        row = layout.row()
        row.template_list("SYNTHPIPE_UL_classes", "", sp, "classes", sp, "classes_index", rows=3)
        col = row.column(align=True)
        col.operator("synthpipe.class_add", text="", icon='ADD')
        col.operator("synthpipe.class_remove", text="", icon='REMOVE')
        col.operator("synthpipe.classes_from_models", text="", icon='IMPORT')
        if 0 <= sp.classes_index < len(sp.classes):
            item = sp.classes[sp.classes_index]
            layout.prop(item, "size", text="Height of '%s' (0: built-in)" % item.name)
        row = layout.row(align=True)
        row.label(text="Export")
        row.prop(sp, "export_materials", toggle=True)
        row.prop(sp, "export_models", toggle=True)
        row.prop(sp, "export_environments", toggle=True)
        layout.prop(sp, "allow_unsupported")
        row = layout.row(align=True)
        row.prop(sp, "run_check")
        row.prop(sp, "cli_path", text="")
        row = layout.row(align=True)
        row.prop(sp, "bake_resolution")
        row.prop(sp, "bake_samples")
        probs = _problems(context)
        errs = validate.errors(probs)
        row = layout.row()
        row.scale_y = 1.4
        row.enabled = bool(sp.db_path)
        row.operator("synthpipe.export", icon='EXPORT')
        layout.operator("synthpipe.validate", icon='VIEWZOOM')
        if probs:
            layout.label(text="%d errors, %d warnings" % (len(errs), len(probs) - len(errs)),
                         icon='ERROR' if errs else 'INFO')
            box = layout.box()
            for p in probs[:40]:
                r = box.row()
                r.alert = p.severity == 'ERROR'
                r.label(text=str(p), icon='ERROR' if p.severity == 'ERROR' else 'INFO')
            if len(probs) > 40:
                box.label(text="... %d more (Check Problems lists them all)" % (len(probs) - 40))


classes = (
    SYNTHPIPE_OT_tag_add,
    SYNTHPIPE_OT_tag_remove,
    SYNTHPIPE_OT_class_add,
    SYNTHPIPE_OT_class_remove,
    SYNTHPIPE_OT_classes_from_models,
    SYNTHPIPE_OT_expose_add,
    SYNTHPIPE_OT_expose_remove,
    SYNTHPIPE_UL_tags,
    SYNTHPIPE_UL_classes,
    SYNTHPIPE_UL_exposed,
    SYNTHPIPE_PT_material,
    SYNTHPIPE_PT_object,
    SYNTHPIPE_PT_scene,
)
