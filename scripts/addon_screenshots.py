"""Take the screenshots of docs/artist-guide.md (docs/images/addon-*.png).

Needs a windowed Blender (3.4+): run it through scripts/addon_screenshots.sh,
which starts Blender under Xvfb (Debian: apt-get install xvfb), or by hand:

    xvfb-run -a -s "-screen 0 1600x1000x24" blender --factory-startup \
        --enable-event-simulate --window-geometry 0 0 1600 1000 \
        -P scripts/addon_screenshots.py -- [--out DIR]

It registers the add-on from the source tree (as tests/blender/run.py does),
builds a small demo file (a material library of finished materials on swatch
spheres; two chairs and a TV with dummy slots), arranges the UI from timer
callbacks (``--enable-event-simulate`` lets it switch the 3D view's sidebar
to the synthpipe tab with simulated Ctrl+wheel events: the real input is
ignored meanwhile; Blender's own properties panels are re-registered closed
so that the synthpipe panels are in view), takes the screenshots with
``bpy.ops.screen.screenshot_area`` / ``screenshot`` and quits.  Nothing is
saved; only the PNGs are written.
"""

import math
import os
import sys
import traceback

import bpy
import bmesh
from mathutils import Euler, Matrix, Vector

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _args():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    out = os.path.join(ROOT, "docs", "images")
    if "--out" in argv:
        out = os.path.abspath(argv[argv.index("--out") + 1])
    return out


OUT = _args()


def load_addon():
    sys.path.insert(0, os.path.join(ROOT, "tests", "blender"))
    import run  # tests/blender/run.py: addon/ as the package 'synthpipe'
    mod = run.load_addon()
    mod.register()
    return mod


# --- the demo file ---------------------------------------------------------------

MATERIALS = [
    # name, color, universal tags, targets
    ("Oak planks", (0.55, 0.33, 0.15), ["wood", "furniture"], []),
    ("Walnut", (0.25, 0.13, 0.06), ["wood"], []),
    ("Pine", (0.80, 0.62, 0.38), ["wood"], []),
    ("Linen", (0.78, 0.74, 0.64), ["fabric"], []),
    ("Red checked fabric", (0.60, 0.05, 0.05), ["fabric"], []),
    ("Brushed steel", (0.55, 0.56, 0.58), ["metal"], []),
    ("Brass", (0.75, 0.55, 0.20), ["metal"], []),
    ("Matte black plastic", (0.03, 0.03, 0.03), ["plastic"], []),
    ("White plastic", (0.85, 0.85, 0.85), ["plastic"], []),
    ("Black rubber", (0.02, 0.02, 0.02), ["rubber"], ["tire"]),
    ("TV screen off", (0.01, 0.01, 0.012), [], ["tv_screen"]),
    ("TV test pattern", (0.20, 0.45, 0.80), [], ["tv_screen"]),
    ("TV news studio", (0.75, 0.30, 0.10), [], ["tv_screen"]),
    ("Chrome", (0.90, 0.90, 0.92), [], []),  # fixed
]
EFFECTS = {
    # the materials with an own "Accepts effects" list (docs/format-database.md#effect-acceptance)
    "Black rubber": {'DIRT'},
    "Brushed steel": {'RUST', 'SCRATCHES'},
    "Chrome": {'SCRATCHES'},
    "TV screen off": set(),   # never
}
DUMMIES = [
    # name, color, kind, tags or target
    ("seat", (1.0, 0.0, 1.0), "TAGS", ["wood", "fabric"]),
    ("frame", (0.0, 1.0, 1.0), "TAGS", ["wood", "metal"]),
    ("legs", (1.0, 1.0, 0.0), "TAGS", ["metal", "plastic"]),
    ("screen", (0.0, 1.0, 0.0), "TARGET", "tv_screen"),
    ("case", (1.0, 0.5, 0.0), "TAGS", ["plastic"]),
]


def _material(name, color):
    m = bpy.data.materials.new(name)
    m.use_nodes = True
    bsdf = m.node_tree.nodes.get("Principled BSDF")
    if bsdf is not None:
        bsdf.inputs["Base Color"].default_value = color + (1.0,)
    m.diffuse_color = color + (1.0,)
    return m


def _box(bm, centre, size, mat):
    res = bmesh.ops.create_cube(bm, size=1.0,
                                matrix=Matrix.Translation(centre) @ Matrix.Diagonal(size + (1.0,)))
    for f in {f for v in res["verts"] for f in v.link_faces}:
        f.material_index = mat


def _cylinder(bm, centre, radius, depth, mat, segments=24):
    res = bmesh.ops.create_cone(bm, cap_ends=True, segments=segments, radius1=radius,
                                radius2=radius, depth=depth,
                                matrix=Matrix.Translation(centre))
    for f in {f for v in res["verts"] for f in v.link_faces}:
        f.material_index = mat


def _object(name, build, mats, cls, location):
    me = bpy.data.meshes.new(name)
    bm = bmesh.new()
    build(bm)
    bm.to_mesh(me)
    bm.free()
    for m in mats:
        me.materials.append(m)
    ob = bpy.data.objects.new(name, me)
    ob.location = location
    ob.synthpipe.export = True
    ob.synthpipe.semantic_class = cls
    bpy.context.scene.collection.objects.link(ob)
    return ob


def build_demo():
    for coll in (bpy.data.objects, bpy.data.meshes, bpy.data.materials):
        for idb in list(coll):
            coll.remove(idb)
    mats = {}
    lib = bpy.data.collections.new("Material library")
    bpy.context.scene.collection.children.link(lib)
    for i, (name, color, tags, targets) in enumerate(MATERIALS):
        m = _material(name, color)
        p = m.synthpipe
        p.universal = bool(tags)
        p.targeted = bool(targets)
        for t in tags:
            p.tags.add().name = t
        for t in targets:
            p.targets.add().name = t
        if name == "Pine":
            p.pool = {'TRAIN', 'VAL'}
        if name in EFFECTS:   # an own effect list; the others take their class's
            p.effects_own = True
            p.effects = EFFECTS[name]
        mats[name] = m
        # a swatch sphere per finished material (stage 1: the material library)
        me = bpy.data.meshes.new("swatch " + name)
        bm = bmesh.new()
        bmesh.ops.create_uvsphere(bm, u_segments=24, v_segments=12, radius=0.18)
        bm.to_mesh(me)
        bm.free()
        me.materials.append(m)
        ob = bpy.data.objects.new("swatch " + name, me)
        ob.location = (-1.6 + (i % 7) * 0.45, -2.2 - (i // 7) * 0.45, 0.18)
        lib.objects.link(ob)
    for name, color, kind, what in DUMMIES:
        m = _material(name, color)
        p = m.synthpipe
        p.role = 'DUMMY'
        p.dummy_kind = kind
        if kind == "TAGS":
            for t in what:
                p.dummy_tags.add().name = t
        else:
            p.dummy_target = what
        mats[name] = m

    def chair_a(bm):
        _box(bm, (0, 0, 0.45), (0.46, 0.46, 0.05), 0)              # seat
        _box(bm, (0, 0.21, 0.75), (0.46, 0.04, 0.55), 1)           # back (frame)
        for x in (-0.2, 0.2):
            for y in (-0.2, 0.2):
                _box(bm, (x, y, 0.21), (0.04, 0.04, 0.42), 2)      # legs

    def chair_b(bm):
        _cylinder(bm, (0, 0, 0.55), 0.2, 0.06, 0)                  # round seat
        for k in range(3):
            a = 2 * math.pi * k / 3
            _box(bm, (0.13 * math.cos(a), 0.13 * math.sin(a), 0.26), (0.035, 0.035, 0.52), 1)
        _cylinder(bm, (0, 0, 0.2), 0.16, 0.03, 1)                  # foot ring

    def tv(bm):
        _box(bm, (0, 0, 0.55), (0.9, 0.06, 0.55), 1)               # case
        _box(bm, (0, -0.032, 0.55), (0.82, 0.01, 0.47), 0)         # screen
        _box(bm, (0, 0, 0.15), (0.08, 0.08, 0.3), 2)               # stand (fixed chrome)
        _box(bm, (0, 0, 0.01), (0.4, 0.25, 0.02), 2)

    objs = {
        "Chair": _object("Chair", chair_a, [mats["seat"], mats["frame"], mats["legs"]],
                         "chair", (0, 0, 0)),
        "Stool": _object("Stool", chair_b, [mats["seat"], mats["legs"]], "chair", (0, 1.2, 0)),
        "TV": _object("TV", tv, [mats["screen"], mats["case"], mats["Chrome"]], "tv",
                      (0, 2.6, 0)),
    }
    sc = bpy.context.scene.synthpipe
    for name, cid, fx in (("chair", 1, {'DIRT', 'SCRATCHES'}), ("tv", 3, {'DIRT'})):
        c = sc.classes.add()
        c.name, c.class_id, c.effects = name, cid, fx
    np_ = getattr(bpy.context.scene, "synthpipe_native", None)   # the render preview
    if np_ is not None:
        np_.effects = {'DIRT'}
        np_.effect_amount = 0.5
    sc.preview_count = 9
    sc.preview_seed = 7
    sc.db_path = "//materials_db/"
    return mats, objs


# --- UI helpers --------------------------------------------------------------

def window():
    return bpy.context.window_manager.windows[0]


def area(kind):
    areas = [a for a in window().screen.areas if a.type == kind]
    return max(areas, key=lambda a: a.width * a.height) if areas else None


def region(a, kind='WINDOW'):
    return [r for r in a.regions if r.type == kind][0]


def widen_right_column(pixels, taller):
    """Move the border between the 3D view and the editors on its right, and
    the one between the outliner and the properties editor."""
    a = area('VIEW_3D')
    with bpy.context.temp_override(window=window(), screen=window().screen, area=a):
        bpy.ops.screen.area_move(x=a.x + a.width, y=a.y + a.height // 2, delta=-pixels)
    p = area('PROPERTIES')
    with bpy.context.temp_override(window=window(), screen=window().screen, area=p):
        bpy.ops.screen.area_move(x=p.x + p.width // 2, y=p.y + p.height, delta=taller)


def fold_builtin_panels(contexts=("material", "object", "scene")):
    """Re-register Blender's own properties panels of these tabs as closed by
    default (appended after ours, so the synthpipe panels come first): what a
    user gets by collapsing them.  Only for this session's screenshots."""
    def subclasses(c):
        for sub in c.__subclasses__():
            yield sub
            yield from subclasses(sub)
    panels = [c for c in set(subclasses(bpy.types.Panel))
              if getattr(c, "bl_space_type", "") == 'PROPERTIES'
              and getattr(c, "bl_context", "") in contexts
              and not c.__name__.startswith("SYNTHPIPE_")
              and "bl_rna" in c.__dict__]
    tops = [c for c in panels if not getattr(c, "bl_parent_id", "")]
    kids = [c for c in panels if getattr(c, "bl_parent_id", "")]
    for c in kids + tops:
        bpy.utils.unregister_class(c)
    for c in tops:
        if getattr(c, "bl_idname", c.__name__).endswith("context_material"):
            bpy.utils.register_class(c)  # the slot list stays open
            continue
        c.bl_options = set(getattr(c, "bl_options", set())) | {'DEFAULT_CLOSED'}
        bpy.utils.register_class(c)
    for c in kids:
        bpy.utils.register_class(c)


_drawn = {"n": 0}


def count_sidebar_draws():
    """Count the draws of the preview panel: it is drawn only when its tab is shown."""
    from synthpipe import preview
    cls = preview.SYNTHPIPE_PT_preview
    orig = cls.draw

    def draw(self, context):
        _drawn["n"] += 1
        orig(self, context)
    cls.draw = draw


def sidebar_to_synthpipe():
    """Show the synthpipe tab of the 3D view's sidebar: a click on the tab (the
    fourth, after Item, Tool and View; 172 px below the region's top at the
    factory settings' UI scale), then Ctrl+wheel steps if that missed; done
    when the preview panel draws."""
    for attempt in range(6):
        a = area('VIEW_3D')
        _drawn["n"] = 0
        a.tag_redraw()
        yield 0.4
        if _drawn["n"]:
            return
        r = region(a, 'UI')
        if attempt == 0:
            click(r.x + r.width - 10, r.y + r.height - 172)
        else:
            x, y = r.x + r.width // 2, r.y + r.height // 2
            w = window()
            w.event_simulate('MOUSEMOVE', 'NOTHING', x=x, y=y)
            w.event_simulate('WHEELDOWNMOUSE', 'PRESS', x=x, y=y, ctrl=True)
        yield 0.4
    raise RuntimeError("could not switch the sidebar to the synthpipe tab")


def click(x, y):
    w = window()
    w.event_simulate('MOUSEMOVE', 'NOTHING', x=x, y=y)
    w.event_simulate('LEFTMOUSE', 'PRESS', x=x, y=y)
    w.event_simulate('LEFTMOUSE', 'RELEASE', x=x, y=y)
    w.event_simulate('MOUSEMOVE', 'NOTHING', x=5, y=5)


def fold_object_transform():
    """Collapse the object tab's Transform panel (open in Blender's startup
    file, so not affected by fold_builtin_panels): a click on its header, the
    first one below the object's name."""
    a = area('PROPERTIES')
    click(a.x + a.width // 2, a.y + a.height - 116)


def shot_area(a, name):
    path = os.path.join(OUT, name)
    with bpy.context.temp_override(window=window(), screen=window().screen, area=a,
                                   region=region(a)):
        bpy.ops.screen.screenshot_area(filepath=path, check_existing=False)
    print("screenshot:", path)


def shot_window(name):
    path = os.path.join(OUT, name)
    with bpy.context.temp_override(window=window(), screen=window().screen):
        bpy.ops.screen.screenshot(filepath=path, check_existing=False)
    print("screenshot:", path)


def activate(obj, slot=0):
    vl = bpy.context.view_layer
    for o in bpy.context.scene.objects:
        o.select_set(False)
    obj.select_set(True)
    vl.objects.active = obj
    obj.active_material_index = slot


def props_tab(context_name):
    a = area('PROPERTIES')
    a.spaces.active.context = context_name
    a.tag_redraw()


def frame_view(objs, rotation, factor=0.85, shift=0.0):
    a = area('VIEW_3D')
    sp = a.spaces.active
    r3d = sp.region_3d
    r3d.view_perspective = 'PERSP'
    r3d.view_rotation = Euler(rotation).to_quaternion()
    lo = Vector((1e9, 1e9, 1e9))
    hi = -lo
    for o in objs:
        for c in o.bound_box:
            p = o.matrix_world @ Vector(c)
            lo = Vector(map(min, lo, p))
            hi = Vector(map(max, hi, p))
    r3d.view_location = (lo + hi) / 2 + Vector((shift * (hi.x - lo.x), 0, 0))
    r3d.view_distance = (hi - lo).length * factor
    a.tag_redraw()


# --- the sequence ---------------------------------------------------------------

def sequence():
    mats, objs = build_demo()
    fmt = bpy.context.scene.render.image_settings  # the screenshots' PNG settings
    fmt.file_format = 'PNG'
    fmt.color_mode = 'RGB'
    fmt.compression = 100
    v3d = area('VIEW_3D')
    sp = v3d.spaces.active
    sp.show_region_ui = True
    sp.shading.type = 'SOLID'
    sp.shading.color_type = 'MATERIAL'
    sp.overlay.show_floor = True
    fold_builtin_panels()
    yield 0.5
    widen_right_column(220, 160)
    yield 0.5
    activate(objs["Chair"])  # with an active object the sidebar has all its tabs
    yield from sidebar_to_synthpipe()

    # stage 1: a finished universal material, a "both" material, a targeted one
    lib = {o.name: o for o in bpy.data.collections["Material library"].objects}
    activate(lib["swatch Oak planks"])
    yield 0.5  # the editor offers the material tab once it has drawn the object
    props_tab('MATERIAL')
    yield 1.0
    shot_area(area('PROPERTIES'), "addon-material-finished.png")
    activate(lib["swatch Black rubber"])
    yield 1.0
    shot_area(area('PROPERTIES'), "addon-material-both.png")
    # stage 2: a dummy placeholder on a model, the model's object panel
    activate(objs["Chair"], 0)
    yield 1.0
    shot_area(area('PROPERTIES'), "addon-material-dummy.png")
    activate(objs["TV"], 0)
    yield 1.0
    shot_area(area('PROPERTIES'), "addon-material-dummy-target.png")
    activate(objs["Chair"])
    props_tab('OBJECT')
    yield 1.0
    fold_object_transform()
    for _ in range(6):  # the panels slide into place: redraw until they settle
        area('PROPERTIES').tag_redraw()
        yield 0.3
    shot_area(area('PROPERTIES'), "addon-object.png")
    props_tab('SCENE')
    yield 1.0
    shot_area(area('PROPERTIES'), "addon-scene.png")

    # the randomizer check
    vl = bpy.context.view_layer
    for o in bpy.context.scene.objects:
        o.select_set(o.name in objs)
    vl.objects.active = objs["Chair"]
    with bpy.context.temp_override(window=window(), area=area('VIEW_3D'),
                                   region=region(area('VIEW_3D'))):
        bpy.ops.synthpipe.preview_variants()
    for o in bpy.context.scene.objects:
        o.select_set(False)
    grid = list(bpy.data.collections["synthpipe preview"].objects) + list(objs.values())
    frame_view(grid, (math.radians(40), 0, math.radians(6)), 0.7, 0.04)
    yield 1.5
    shot_area(area('VIEW_3D'), "addon-preview.png")
    shot_window("addon-overview.png")
    chairs = [o for o in grid if o.name.startswith("Chair #")]
    frame_view(chairs, (math.radians(18), 0, math.radians(2)))
    yield 1.5
    shot_area(area('VIEW_3D'), "addon-preview-closeup.png")
    with bpy.context.temp_override(window=window(), area=area('VIEW_3D'),
                                   region=region(area('VIEW_3D'))):
        bpy.ops.synthpipe.preview_remove()

    # problems: a universal material without tags, a dummy nothing can fill
    bad = _material("Glossy paint", (0.1, 0.3, 0.1))
    bad.synthpipe.universal = True
    me = bpy.data.meshes.new("swatch Glossy paint")
    bm = bmesh.new()
    bmesh.ops.create_uvsphere(bm, u_segments=24, v_segments=12, radius=0.18)
    bm.to_mesh(me)
    bm.free()
    me.materials.append(bad)
    sw = bpy.data.objects.new("swatch Glossy paint", me)
    sw.location = (1.6, -2.65, 0.18)
    bpy.data.collections["Material library"].objects.link(sw)
    activate(sw)
    yield 0.5
    props_tab('MATERIAL')
    yield 1.0
    shot_area(area('PROPERTIES'), "addon-problem-material.png")
    leather = _material("cushion", (0.3, 0.0, 0.3))
    leather.synthpipe.role = 'DUMMY'
    leather.synthpipe.dummy_tags.add().name = "leather"
    objs["Stool"].data.materials.append(leather)
    objs["Stool"].synthpipe.semantic_class = ""
    activate(objs["Stool"], 2)
    yield 0.5
    props_tab('MATERIAL')
    yield 1.0
    shot_area(area('PROPERTIES'), "addon-problem-dummy.png")
    props_tab('OBJECT')
    for _ in range(4):
        area('PROPERTIES').tag_redraw()
        yield 0.3
    shot_area(area('PROPERTIES'), "addon-problem-object.png")


def main():
    bpy.context.preferences.view.show_splash = False  # before the window opens
    os.makedirs(OUT, exist_ok=True)
    load_addon()
    count_sidebar_draws()
    gen = sequence()

    def tick():
        try:
            return next(gen)
        except StopIteration:
            pass
        except Exception:
            traceback.print_exc()
            sys.stdout.flush()
            os._exit(1)
        bpy.ops.wm.quit_blender()
        return None

    bpy.app.timers.register(tick, first_interval=1.0)


main()
