# SPDX-License-Identifier: GPL-3.0-or-later
"""The add-on's data: PropertyGroups on Material, Object and Scene.

The names and fields follow addon/DESIGN.md exactly (the preview module reads
them too).  Everything is stored in the .blend file as ID properties, so it
survives save and reload and is visible to a headless Blender that registers
the add-on after loading the file (addon/cli.py).

Helpers used by the rest of the add-on (and usable by the preview module):

- ``slug(text)``: lowercase token of [a-z0-9_] (the default database id);
- ``material_db_id(mat)``, ``object_db_id(obj)``: the effective ids;
- ``material_kind(mat)``: 'universal', 'targeted', 'both' or 'fixed';
- ``pool_list(prop_set)``: the ``pool`` attribute value ('' for all pools);
- ``effect_list(prop_set)``: an effects list ('dirt rust', '' for none), in
  the database's order;
- ``material_effects(mat)``: the material's own accepted effects as such a
  list, or None when it has no list of its own (its model's class decides);
- ``names(collection)``: the non-empty names of a tag collection, stripped.
"""

import re
import unicodedata

import bpy
from bpy.props import (BoolProperty, CollectionProperty, EnumProperty, FloatProperty,
                       IntProperty, StringProperty)

# --------------------------------------------------------------------------- helpers

_SLUG_BAD = re.compile(r"[^a-z0-9_]+")


def slug(text, fallback="item"):
    """A database token from a display name: 'Oak Planks.001' -> 'oak_planks_001'.

    Accents are dropped (NFKD), letters lowercased, every run of other
    characters (spaces, dots, dashes, ...) becomes one '_', and leading or
    trailing '_' are stripped.  An empty result gives ``fallback``.
    """
    text = unicodedata.normalize("NFKD", text or "")
    text = text.encode("ascii", "ignore").decode("ascii").lower()
    text = _SLUG_BAD.sub("_", text).strip("_")
    return text or fallback


TOKEN_RE = re.compile(r"^[A-Za-z0-9_.\-]+$")


def is_token(text):
    """True when ``text`` is a database token: one or more of A-Z a-z 0-9 _ . -"""
    return bool(text) and TOKEN_RE.match(text) is not None


def names(collection):
    """The stripped, non-empty ``name`` values of a collection of SYNTHPIPE_TagItem."""
    out = []
    for item in collection:
        n = item.name.strip()
        if n:
            out.append(n)
    return out


def material_db_id(mat):
    """The database id of a material: its ``db_id`` or the slug of its name."""
    p = mat.synthpipe
    return p.db_id.strip() or slug(mat.name, "material")


def object_db_id(obj):
    """The database id of a model object: its ``db_id`` or the slug of its name."""
    p = obj.synthpipe
    return p.db_id.strip() or slug(obj.name, "model")


def material_kind(mat):
    """The ``kind`` attribute of a FINISHED material."""
    p = mat.synthpipe
    if p.universal and p.targeted:
        return "both"
    if p.universal:
        return "universal"
    if p.targeted:
        return "targeted"
    return "fixed"


_POOL_ORDER = (("TRAIN", "train"), ("VAL", "val"), ("TEST", "test"))


def pool_list(pool):
    """'train val' for {'TRAIN', 'VAL'}; '' (no attribute: every pool) for the empty set."""
    return " ".join(name for key, name in _POOL_ORDER if key in pool)


EFFECTS = ("dirt", "rust", "scratches", "icing")   # the database's order

EFFECT_ITEMS = (
    ('DIRT', "Dirt", "Dirt and grime, gathering low and in creases"),
    ('RUST', "Rust", "Rust patches (metals)"),
    ('SCRATCHES', "Scratches", "Thin directional scratches"),
    ('ICING', "Icing", "Ice and frost on upward-facing surfaces"),
)


def effect_list(effects):
    """'dirt scratches' for {'SCRATCHES', 'DIRT'}; '' for the empty set."""
    return " ".join(e for e in EFFECTS if e.upper() in effects)


def material_effects(mat):
    """The ``accept`` list of the material's <effects> element, or None (no element)."""
    p = mat.synthpipe
    return effect_list(p.effects) if p.effects_own else None


def auto_preview_spacing(scene):
    """1.5 x the largest dimension of the scene's exported models (3.0 without models)."""
    largest = 0.0
    for obj in scene.objects:
        p = getattr(obj, "synthpipe", None)
        if p is not None and p.export:
            from . import models
            largest = max(largest, models.size(obj))
    return 1.5 * largest if largest > 0.0 else 3.0


# --------------------------------------------------------------------------- suggestions


def _search_for(kind):
    """A StringProperty search callback offering the suggestions of ``kind``."""
    def search(self, context, edit_text):
        from . import validate
        needle = (edit_text or "").lower()
        return [s for s in validate.suggestions(kind, context) if needle in s.lower()]
    return search


def _tag_search(self, context, edit_text):
    """Suggestions for a SYNTHPIPE_TagItem: what it is depends on where it lives."""
    from . import validate
    path = ""
    try:
        path = self.path_from_id()
    except (ValueError, AttributeError):
        pass
    if isinstance(self.id_data, bpy.types.Object):
        kind = "model_tags"
    elif ".targets[" in path:
        kind = "targets"
    else:
        kind = "tags"  # material tags and dummy tags share the vocabulary
    needle = (edit_text or "").lower()
    return [s for s in validate.suggestions(kind, context) if needle in s.lower()]


def _exposed_search(self, context, edit_text):
    """The exposed colour inputs of the material (the palette colour candidates)."""
    from . import graph
    mat = self.id_data
    try:
        names = [e.name for e in graph.build(mat).exposes if e.type == "color"]
    except Exception:  # never break the UI
        names = []
    needle = (edit_text or "").lower()
    return sorted(n for n in names if needle in n.lower())


_POOL_ITEMS = (
    ("TRAIN", "train", "May be used in the training split"),
    ("VAL", "val", "May be used in the validation split"),
    ("TEST", "test", "May be used in the test split"),
)

# --------------------------------------------------------------------------- groups


class SYNTHPIPE_TagItem(bpy.types.PropertyGroup):
    """One tag, target or class-like token in a list."""
    name: StringProperty(
        name="Name",
        description="A token: letters, digits, '_', '.', '-' (no spaces)",
        search=_tag_search,
        search_options={'SUGGESTION', 'SORT'},
    )


class SYNTHPIPE_ClassItem(bpy.types.PropertyGroup):
    """A semantic class of database.xml."""
    name: StringProperty(
        name="Class",
        description="Class name (a token), the label of the models that use it",
        search=_search_for("classes"),
        search_options={'SUGGESTION', 'SORT'},
    )
    class_id: IntProperty(
        name="Id",
        description="Label value of the class in the id passes (1 or more; 0 is the background)",
        default=1, min=1,
    )
    effects: EnumProperty(
        name="Effects",
        description="Procedural effects the materials of this class's models accept when a "
                    "material has no list of its own (none selected: none)",
        items=EFFECT_ITEMS, options={'ENUM_FLAG'}, default=set(),
    )
    size: FloatProperty(
        name="Height",
        description="Typical real-world height of the class's models, for the size check of "
                    "Prepare Model and the export (0: the built-in table of common classes, "
                    "else no class check)",
        default=0.0, min=0.0, subtype='DISTANCE', unit='LENGTH',
    )


class SYNTHPIPE_ExposedItem(bpy.types.PropertyGroup):
    """A Value or RGB node of the material's node tree exposed as a named input
    (docs/format-graph.md#exposed-inputs-randomisable-materials)."""
    node: StringProperty(
        name="Node",
        description="The Value or RGB node (its name in the material's node tree)",
        default="",
    )
    name: StringProperty(
        name="Name",
        description="The input's name in the database, a token (empty: a slug of the node name)",
        default="",
    )
    use_range: BoolProperty(
        name="Range", default=False,
        description="Give the range a scenario should draw a value from (Value nodes)")
    min: FloatProperty(name="Min", default=0.0, description="Smallest value")
    max: FloatProperty(name="Max", default=1.0, description="Largest value")


class SYNTHPIPE_MaterialProps(bpy.types.PropertyGroup):
    role: EnumProperty(
        name="Role",
        description="What this material is for the database",
        items=(
            ('FINISHED', "Finished", "A finished material of the database (exported)"),
            ('DUMMY', "Dummy placeholder",
             "A placeholder on a model's slot naming tags or a target; replaced by random "
             "finished materials when scenes are sampled"),
        ),
        default='FINISHED',
    )
    universal: BoolProperty(
        name="Universal",
        description="Tagged material: may replace any dummy slot that shares one of its tags",
        default=False,
    )
    targeted: BoolProperty(
        name="Targeted",
        description="Special material: may only fill dummy slots asking for one of its targets",
        default=False,
    )
    tags: CollectionProperty(type=SYNTHPIPE_TagItem, name="Tags")
    tags_index: IntProperty(name="Active tag", default=0)
    targets: CollectionProperty(type=SYNTHPIPE_TagItem, name="Targets")
    targets_index: IntProperty(name="Active target", default=0)
    pool: EnumProperty(
        name="Pool",
        description="Dataset splits this material may be used in (none selected: all)",
        items=_POOL_ITEMS, options={'ENUM_FLAG'}, default=set(),
    )
    db_id: StringProperty(
        name="Database id",
        description="Id in the database (empty: a slug of the material name)",
        default="",
    )
    effects_own: BoolProperty(
        name="Own effect list",
        description="This material decides which procedural effects it accepts, on every model "
                    "(off: the class of the model it is on decides)",
        default=False,
    )
    effects: EnumProperty(
        name="Accepts effects",
        description="Procedural effects (dirt, rust, scratches, icing) this material may wear "
                    "(none selected: none)",
        items=EFFECT_ITEMS, options={'ENUM_FLAG'}, default=set(),
    )
    exposed: CollectionProperty(type=SYNTHPIPE_ExposedItem, name="Exposed inputs")
    exposed_index: IntProperty(name="Active exposed input", default=0)
    palette_input: StringProperty(
        name="Palette colour",
        description="The exposed colour input a palette drives (its name; empty: none)",
        default="",
        search=_exposed_search,
        search_options={'SUGGESTION', 'SORT'},
    )
    dummy_kind: EnumProperty(
        name="Placeholder kind",
        items=(
            ('TAGS', "Tags", "Filled by universal materials sharing one of the tags"),
            ('TARGET', "Target", "Filled by targeted materials listing the target"),
        ),
        default='TAGS',
    )
    dummy_tags: CollectionProperty(type=SYNTHPIPE_TagItem, name="Slot tags")
    dummy_tags_index: IntProperty(name="Active slot tag", default=0)
    dummy_target: StringProperty(
        name="Target",
        description="The target this slot asks for (e.g. tv_screen, tire)",
        default="",
        search=_search_for("targets"),
        search_options={'SUGGESTION', 'SORT'},
    )


class SYNTHPIPE_ObjectProps(bpy.types.PropertyGroup):
    export: BoolProperty(
        name="Export as model",
        description="Export this object as a model of the database",
        default=False,
    )
    semantic_class: StringProperty(
        name="Class",
        description="Semantic class of the model (the label of its pixels)",
        default="",
        search=_search_for("classes"),
        search_options={'SUGGESTION', 'SORT'},
    )
    db_id: StringProperty(
        name="Database id",
        description="Id in the database (empty: a slug of the object name)",
        default="",
    )
    tags: CollectionProperty(type=SYNTHPIPE_TagItem, name="Model tags")
    tags_index: IntProperty(name="Active model tag", default=0)
    pool: EnumProperty(
        name="Pool",
        description="Dataset splits this model may be used in (none selected: all)",
        items=_POOL_ITEMS, options={'ENUM_FLAG'}, default=set(),
    )
    support: BoolProperty(
        name="Support surface",
        description="This empty, a descendant of a model, marks a support surface of that "
                    "model (a table top, a shelf): the square of its display size in its own "
                    "X and Y, at its height, on which a scenario's <place><on> sets objects. "
                    "Its name in the database is its Database id (empty: a slug of its name)",
        default=False,
    )


def _get_spacing(self):
    value = self.get("preview_spacing_value", 0.0)
    if value > 0.0:
        return value
    return auto_preview_spacing(self.id_data)


def _set_spacing(self, value):
    self["preview_spacing_value"] = max(0.0, float(value))


class SYNTHPIPE_SceneProps(bpy.types.PropertyGroup):
    db_path: StringProperty(
        name="Database",
        description="The database folder: the export target, and the reference database "
                    "whose tags, targets and classes are suggested",
        default="", subtype='DIR_PATH',
    )
    db_name: StringProperty(
        name="Database name",
        description="Display name written to database.xml (empty: keep the existing name, "
                    "else the folder name)",
        default="",
    )
    cli_path: StringProperty(
        name="synthpipe program",
        description="The synthpipe command line used to check the export (empty: "
                    "$SYNTHPIPE_CLI, else synthpipe on PATH)",
        default="", subtype='FILE_PATH',
    )
    export_materials: BoolProperty(
        name="Materials", default=True,
        description="Export the finished materials (off: keep the database's materials)")
    export_models: BoolProperty(
        name="Models", default=True,
        description="Export the marked objects as models (off: keep the database's models)")
    export_environments: BoolProperty(
        name="Environments", default=True,
        description="Export the worlds' environment textures (off: keep the database's)")
    run_check: BoolProperty(
        name="Check with synthpipe", default=True,
        description="Run 'synthpipe check' on the new database before it replaces the old one")
    allow_unsupported: BoolProperty(
        name="Allow unsupported nodes", default=False,
        description="Export node materials without their unsupported nodes (each dropped "
                    "with a warning and recorded in the material file) instead of refusing "
                    "the export")
    bake_resolution: IntProperty(
        name="Bake size", default=1024, min=8, max=16384,
        description="Width and height of the images baked for unsupported inputs")
    bake_samples: IntProperty(
        name="Bake samples", default=16, min=1, max=4096,
        description="Cycles samples per pixel when baking unsupported inputs")
    preview_count: IntProperty(
        name="Previews", default=9, min=1, max=64,
        description="Number of random material assignments shown by the randomizer check")
    preview_seed: IntProperty(name="Seed", default=0, min=0,
                              description="Seed of the randomizer check")
    preview_page: IntProperty(name="Page", default=0, min=0,
                              description="Page of the randomizer check")
    preview_spacing: FloatProperty(
        name="Spacing",
        description="Distance between preview copies (0: automatic, 1.5 x the largest model "
                    "size; reading the property always gives the effective value)",
        get=_get_spacing, set=_set_spacing, min=0.0, subtype='DISTANCE', unit='LENGTH',
    )
    preview_random: EnumProperty(
        name="Object Info Random",
        description="How the scenarios of the randomizer check (Copy scenario, Render preview) "
                    "draw each object's Object Info Random, which graph materials read "
                    "(docs/format-scenario.md, Object Info Random)",
        items=(('HASH', "Per sample",
                "No <random> rule: a hash of the sample and the object, no coordinate (the "
                "default of every scenario)"),
               ('UNIFORM', "Coordinate",
                "<random><uniform min=\"0\" max=\"1\"/></random>: the value is a coordinate of "
                "the sequence, spread evenly over the dataset"),
               ('FIXED', "Fixed",
                "<random><fixed/></random>: the same value in every sample (look at one variant "
                "of a material)")),
        default='HASH',
    )
    preview_random_value: FloatProperty(
        name="Value", default=0.5, min=0.0, max=0.999999, precision=3,
        description="Object Info Random of every sample when it is Fixed")
    classes: CollectionProperty(type=SYNTHPIPE_ClassItem, name="Classes")
    classes_index: IntProperty(name="Active class", default=0)


classes = (
    SYNTHPIPE_TagItem,
    SYNTHPIPE_ClassItem,
    SYNTHPIPE_ExposedItem,
    SYNTHPIPE_MaterialProps,
    SYNTHPIPE_ObjectProps,
    SYNTHPIPE_SceneProps,
)

# The pointer properties attached by register(): (ID type, attribute, group).
POINTERS = (
    (bpy.types.Material, "synthpipe", SYNTHPIPE_MaterialProps),
    (bpy.types.Object, "synthpipe", SYNTHPIPE_ObjectProps),
    (bpy.types.Scene, "synthpipe", SYNTHPIPE_SceneProps),
)
