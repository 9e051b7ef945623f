# SPDX-License-Identifier: GPL-3.0-or-later
"""Render preview: the randomizer check rendered by synthpipe's own path tracer.

"Render preview" (``synthpipe.render_preview``) renders the variants of the
randomizer check (addon/preview.py: the selected exported objects, or those
of the current preview grid; page ``preview_page`` of ``preview_count``
variants) with the native module ``_synthpipe`` (native/python,
docs/python-module.md) into ONE image, a contact sheet: per object a block of
``cols x rows`` tiles (``cols = ceil(sqrt(count))``, like the grid), each tile
``tile_size`` pixels square with a label strip under it: the object, the
sample index and ``slot: material`` of every dummy slot, drawn with the
module's built-in 6x10 bitmap font (``_synthpipe.draw_text``).

How a tile is made, so that it shows exactly what the grid and a dataset
show: the open file is exported (addon/export.py) into a temporary database;
per object, the scenario of ``sampling.preview_scenario_xml`` (the one
"Copy scenario" gives: same material rules, same coordinates, same seed)
restricted to that model (its slots' rules keep their coordinates, given
explicitly, and so does the model), plus a fixed camera framing the model
(its bounding box), the first environment map of the export if there is one
and a sun; sample index ``i`` of that scenario is variant ``i`` of the grid
(the test checks the resolved materials against the grid's).  The
native sampler resolves it and the batch renderer renders it (the code of
``synthpipe render``).  The panel's *Effects* (dirt, rust, scratches, icing;
none by default) add an ``<effect>`` per chosen type at the fixed *Amount*,
declared last so they move no coordinate (``effects_xml``): the tiles keep
their materials, and the effects cover the slots whose material the database
(the export) lets wear them.

The render runs in a worker thread that never touches bpy: it renders every
tile at 1, then 4, 16, ... samples per pixel up to ``spp`` (progressive
refinement; each tile's film keeps its samples), composing the sheet in a
numpy buffer (bottom row first, Blender's order); a ``bpy.app.timers``
function copies it into the image (``Image.pixels.foreach_set``, no Python
copy) a few times a second.  "Cancel" (``synthpipe.render_preview_cancel``)
stops it within a fraction of a second (``Renderer.cancel``).

"Render scenario sample" mode renders sample ``scenario_index`` of the
scenario file ``scenario_path`` against the database ``Scene.synthpipe.db_path``
(or, when empty, the export of the open file) at the scenario's image size.

Without the compiled module the add-on works as before; the panel and the
operator say what is missing and how to build it (``build_hint()``).
"""

import atexit
import glob
import importlib
import importlib.machinery
import importlib.util
import math
import os
import shutil
import sys
import tempfile
import threading
import time

import bpy

from .properties import EFFECT_ITEMS

IMAGE_NAME = "synthpipe preview render"
LABEL_BG = (0.06, 0.06, 0.06, 1.0)
LABEL_FG = (0.95, 0.95, 0.95, 1.0)
GAP = 8            # pixels between the blocks of two objects
LABEL_PAD = 3      # pixels around a label's text

# --- the native module, imported lazily ------------------------------------------------

_native = None
_native_error = None


def build_hint():
    return ("build it with scripts/build.sh build (needs python3-dev: scripts/install-deps.sh), "
            "then use build/addon/synthpipe as the add-on, or copy "
            "build/python/_synthpipe*.so into the add-on's _native/ folder, or set "
            "SYNTHPIPE_NATIVE_DIR to build/python (docs/python-module.md)")


def _load_file(path):
    loader = importlib.machinery.ExtensionFileLoader("_synthpipe", path)
    spec = importlib.util.spec_from_file_location("_synthpipe", path, loader=loader)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _native_dir():
    return os.path.join(os.path.dirname(os.path.abspath(__file__)), "_native")


def _candidates():
    """The module files to try, in order: the add-on's _native/ folder, then
    $SYNTHPIPE_NATIVE_DIR."""
    out = sorted(glob.glob(os.path.join(_native_dir(), "_synthpipe*.so")))
    env = os.environ.get("SYNTHPIPE_NATIVE_DIR")
    if env:
        out += sorted(glob.glob(os.path.join(env, "_synthpipe*.so")))
    return out


def load_native(retry=False):
    """The _synthpipe module: from the add-on's _native/ folder, else from
    $SYNTHPIPE_NATIVE_DIR, else from the import path.  Raises ImportError
    with what was tried and how to build it."""
    global _native, _native_error
    if _native is not None:
        return _native
    if _native_error is not None and not retry:
        raise ImportError(_native_error)
    tried = []
    here = _native_dir()
    for path in _candidates():
        try:
            _native = _load_file(path)
            _native_error = None
            return _native
        except ImportError as exc:
            tried.append("%s: %s" % (path, exc))
    try:
        _native = importlib.import_module("_synthpipe")
        _native_error = None
        return _native
    except ImportError as exc:
        tried.append("import _synthpipe: %s" % exc)
    _native_error = ("the native module _synthpipe is not available (tried %s); %s"
                     % ("; ".join(tried) if tried else here, build_hint()))
    raise ImportError(_native_error)


def native_status():
    """(available, message) for the panel; never raises."""
    try:
        mod = load_native()
        return True, "native renderer: %s" % os.path.basename(getattr(mod, "__file__", "_synthpipe"))
    except ImportError as exc:
        return False, str(exc)


# --- planning (main thread: reads bpy) ----------------------------------------------------

def _props(scene):
    return getattr(scene, "synthpipe_native", None)


def levels(spp):
    """The refinement passes: 1, 4, 16, ... then spp."""
    out, n = [], 1
    while n < spp:
        out.append(n)
        n *= 4
    out.append(spp)
    return out


def _bounds(obj):
    """Centre and radius of the model's evaluated geometry in model space (the
    exporter writes the model's parts around the root's origin, models.py)."""
    from . import models
    b = models.bounds(obj)
    if b is None:
        b = ([0.0] * 3, [0.0] * 3)
    lo, hi = [float(x) for x in b[0]], [float(x) for x in b[1]]
    centre = [(a + b) / 2 for a, b in zip(lo, hi)]
    radius = max(1e-3, 0.5 * math.sqrt(sum((b - a) ** 2 for a, b in zip(lo, hi))))
    return centre, radius


def staging_xml(centre, radius, environment=None, fov=40.0):
    """Camera, lights and environment appended to a preview scenario: fixed
    parameters only, declared after the material and model rules, so the
    coordinates of those (and so the materials) do not move."""
    distance = 1.15 * radius / math.sin(math.radians(fov) / 2)
    lines = [
        '  <image width="256" height="256" spp="16"/>',
        "  <camera>",
        '    <azimuth><fixed value="-60"/></azimuth>',
        '    <elevation><fixed value="25"/></elevation>',
        '    <distance><fixed value="%.6g"/></distance>' % distance,
        '    <target_x><fixed value="%.6g"/></target_x>' % centre[0],
        '    <target_y><fixed value="%.6g"/></target_y>' % centre[1],
        '    <target_z><fixed value="%.6g"/></target_z>' % centre[2],
        '    <fov><fixed value="%g"/></fov>' % fov,
        "  </camera>",
    ]
    if environment:
        lines.append('  <environment ids="%s"/>' % environment)
    lines += [
        '  <light name="key" type="sun">',
        '    <azimuth><fixed value="-30"/></azimuth>',
        '    <elevation><fixed value="50"/></elevation>',
        '    <strength><fixed value="%g"/></strength>' % (2.0 if environment else 4.0),
        "  </light>",
    ]
    if not environment:
        lines += [
            '  <light name="fill" type="sun">',
            '    <azimuth><fixed value="150"/></azimuth>',
            '    <elevation><fixed value="20"/></elevation>',
            '    <strength><fixed value="1"/></strength>',
            "  </light>",
        ]
    return "\n".join(lines) + "\n"


def effects_xml(effects, amount):
    """``<effect>`` elements for the effect types ``effects`` (in the
    database's order: dirt, rust, scratches, icing), each at the fixed
    ``amount`` with every other parameter at its default.  Declared last in
    the scenario with automatic coordinates, the amounts take coordinates
    above every other one (docs/format-scenario.md#effect, "Coordinates"), so
    the materials and the model keep theirs; where each effect applies is the
    database's acceptance (the export of the open file), as in a dataset."""
    from .properties import EFFECTS
    lines = []
    for e in EFFECTS:
        if e in effects:
            lines += ['  <effect name="%s" type="%s">' % (e, e),
                      '    <amount><fixed value="%.9g"/></amount>' % amount,
                      "  </effect>"]
    return "".join(line + "\n" for line in lines)


def model_scenario_xml(model, slots, model_coord, seed, samples, name, staging, effects="",
                       random=None):
    """The randomizer check's scenario (sampling.preview_scenario_xml, "Copy
    scenario") for one model: its dummy slots' rules on the coordinates they
    have there (``slots``: (name, coordinate)), the model on
    ``model_coord``, so that its sample i resolves to the grid's variant i;
    plus ``staging`` (camera, lights, environment: fixed parameters, which
    take unused coordinates) and ``effects`` (``effects_xml``: declared
    last, they move no other coordinate); ``random``: the Object Info Random
    setting (preview.random_setting), its rule on the coordinate after the
    model's, so the grid is the same with any setting."""
    from . import sampling
    image, rest = staging.split("\n", 1)
    lines = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        '<scenario format="1" name="%s">' % name,
        '  <sampling samples="%d" seed="%d" sequence="sobol-owen"/>'
        % (samples, sampling.seed_u64(seed)),
        image,
        '  <object name="object">',
        '    <model ids="%s" coord="%d"/>' % (model, model_coord),
    ]
    for n, d in slots:
        lines.append('    <material slot="%s" coord="%d"/>' % (n, d))
    if random:
        rule = sampling.random_rule_xml(random[0], random[1], model_coord + 1)
        if rule:
            lines.append(rule.rstrip("\n"))
    lines.append("  </object>")
    return "\n".join(lines) + "\n" + rest + effects + "</scenario>\n"


class Tile:
    def __init__(self, scenario, index, x, y, label):
        self.scenario = scenario     # path of the scenario file
        self.index = index           # sample index in it
        self.x, self.y = x, y        # top-left corner in the sheet, rows from the top
        self.label = label           # lines
        self.frame = None
        self.materials = None        # {object: {slot: material id}} of the resolved scene
        self.effects = None          # {object: {slot: [effect type]}}: slots with effects only


def _export(context, tmp):
    from . import export
    db = os.path.join(tmp, "db")
    try:
        export.export_database(context.scene, db, scope={'MATERIALS', 'MODELS', 'ENVIRONMENTS'},
                               cli=None, check=False, log=lambda *a, **k: None)
    except export.ExportError as exc:
        problems = [str(p) for p in getattr(exc, "problems", ())]
        raise ValueError("the export for the preview failed: %s%s" % (
            exc, ("\n" + "\n".join(problems)) if problems else ""))
    return db


def _first_environment(db):
    d = os.path.join(db, "environments")
    names = sorted(n[:-4] for n in os.listdir(d) if n.endswith(".xml")) if os.path.isdir(d) else []
    return names[0] if names else None


def plan_grid(context, tmp, tile_size, effects=(), amount=0.5):
    """(db folder, tiles, sheet width, height, report) for the randomizer
    check's variants of the objects it previews, with the procedural
    ``effects`` (types) at ``amount`` where the database accepts them."""
    from . import preview, sampling
    objs = preview.stored_sources() or preview.preview_sources(context)
    if not objs:
        raise ValueError("Select one or more objects marked for export (synthpipe: Export)")
    st = preview.scene_settings(context.scene)
    count, seed, page = st["count"], st["seed"], st["page"]
    names, rows = preview.plan_for(objs, seed, page, count)
    models = [[s for s in preview.object_slots(o) if s is not None] for o in objs]
    dims = sampling.preview_dimensions(models)
    db = _export(context, tmp)
    env = _first_environment(db)
    cols = int(math.ceil(math.sqrt(count)))
    nrows = int(math.ceil(count / cols))
    labels = {}
    for obj in objs:
        for row in rows:
            lines = ["%s #%d" % (obj.name, row["index"])]
            for s, pos, m in row["choices"][obj.name]:
                if s.dummy:
                    lines.append("%s: %s" % (s.name, m.name if m is not None else "(no candidate)"))
            labels[(obj.name, row["index"])] = lines
    nlines = max(len(v) for v in labels.values())
    label_h = nlines * FONT_H + 2 * LABEL_PAD
    cell_h = tile_size + label_h
    tiles = []
    for j, obj in enumerate(objs):
        centre, radius = _bounds(obj)
        own = sorted({sl.name for sl in models[j] if sl.dummy}, key=sampling.id_key)
        xml = model_scenario_xml(preview.model_id(obj), [(n, dims.index(n)) for n in own],
                                 len(dims), seed, (page + 1) * count, "preview-%d" % j,
                                 staging_xml(centre, radius, env), effects_xml(effects, amount),
                                 preview.random_setting(context.scene))
        path = os.path.join(tmp, "scenario_%d.xml" % j)
        with open(path, "w", encoding="utf-8") as fh:
            fh.write(xml)
        bx = j * (cols * tile_size + GAP)
        for k, row in enumerate(rows):
            c, r = k % cols, k // cols
            tiles.append(Tile(path, row["index"], bx + c * tile_size, r * cell_h,
                              labels[(obj.name, row["index"])]))
    width = len(objs) * cols * tile_size + (len(objs) - 1) * GAP
    height = nrows * cell_h
    report = {"objects": [o.name for o in objs], "rows": rows, "names": names}
    if effects:
        from .properties import EFFECTS
        report["effects"] = "%s %.2f" % (" ".join(e for e in EFFECTS if e in effects), amount)
    return db, tiles, (tile_size, tile_size), width, height, label_h, report


def plan_scenario(context, tmp, path, index):
    """One tile: sample ``index`` of the scenario file at ``path``."""
    sp = load_native()
    path = bpy.path.abspath(path)
    if not path or not os.path.isfile(path):
        raise ValueError("scenario file not found: %r" % path)
    dbp = getattr(getattr(context.scene, "synthpipe", None), "db_path", "")
    db = bpy.path.abspath(dbp) if dbp else _export(context, tmp)
    sampler = sp.Sampler(sp.Scenario(path), sp.Database(db))
    if not 0 <= index < len(sampler):
        raise ValueError("sample index %d out of range: the scenario has %d samples"
                         % (index, len(sampler)))
    scene = sampler.scene(index)
    w, h = scene["image"]["width"], scene["image"]["height"]
    lines = ["%s #%d" % (sampler.scenario.name, index)]
    for o in scene["objects"]:
        lines.append("%s: %s" % (o["name"], o["model"]))
        for slot, mat in o["materials"].items():
            lines.append("  %s: %s" % (slot, mat))
    label_h = len(lines) * FONT_H + 2 * LABEL_PAD
    tiles = [Tile(path, index, 0, 0, lines)]
    return db, tiles, (w, h), w, h + label_h, label_h, {"scene": scene}


FONT_W, FONT_H = 6, 10   # _synthpipe.FONT_WIDTH / FONT_HEIGHT (checked at start)


# --- the job: a worker thread and a timer ----------------------------------------------------

class Job:
    """A preview render.  run() is the worker (no bpy); tick() is the timer
    (main thread)."""

    def __init__(self, db, tiles, tile_wh, width, height, label_h, spp, report, tmp=None):
        import numpy as np
        self.sp = load_native()
        self.db, self.tiles = db, tiles
        self.tw, self.th = tile_wh
        self.width, self.height, self.label_h = width, height, label_h
        self.levels = levels(spp)
        self.report = report
        self.tmp = tmp
        self.lock = threading.Lock()
        self.cancelled = threading.Event()
        self.done = threading.Event()
        self.dirty = False
        self.error = None
        self.renderer = None
        self.level = 0
        self.progress = 0.0
        self.started = time.monotonic()
        self.seconds = None
        # the sheet, bottom row first; labels are drawn once, now
        self.sheet = np.zeros((height, width, 4), np.float32)
        self.sheet[:, :, 3] = 1.0
        for t in tiles:
            y = t.y + self.th
            self.sheet[height - y - label_h:height - y, t.x:t.x + self.tw] = LABEL_BG
            fit = max(1, (self.tw - 2 * LABEL_PAD) // FONT_W)   # characters a line can hold
            text = "\n".join(_ascii(s) if len(s) <= fit else _ascii(s)[:fit - 1] + "~"
                             for s in t.label)
            self.sp.draw_text(self.sheet, width, height, t.x + LABEL_PAD, y + LABEL_PAD, text,
                              color=LABEL_FG, flip=True)
        self.dirty = True
        self.thread = None

    # worker ---------------------------------------------------------------
    def run(self):
        import numpy as np
        sp = self.sp
        try:
            db = sp.Database(self.db)
            self.renderer = sp.Renderer(db)
            samplers = {}
            for t in self.tiles:
                if t.scenario not in samplers:
                    samplers[t.scenario] = sp.Sampler(sp.Scenario(t.scenario), db)
                scene = samplers[t.scenario].scene(t.index)
                t.materials = {o["name"]: dict(o["materials"]) for o in scene["objects"]}
                t.effects = {o["name"]: {k: [e["type"] for e in v]
                                         for k, v in o.get("effects", {}).items()}
                             for o in scene["objects"]}
                t.frame = self.renderer.load(scene, width=self.tw, height=self.th,
                                             spp=self.levels[-1])
            total = len(self.tiles) * self.levels[-1]
            for level in self.levels:
                self.level = level
                for t in self.tiles:
                    if self.cancelled.is_set():
                        return
                    if not t.frame.render(level - t.frame.samples):
                        return
                    px = np.frombuffer(t.frame.pixels(flip=True), np.float32)
                    px = px.reshape(self.th, self.tw, 4)
                    y0 = self.height - t.y - self.th
                    with self.lock:
                        self.sheet[y0:y0 + self.th, t.x:t.x + self.tw, :3] = px[:, :, :3]
                        self.dirty = True
                    self.progress = sum(u.frame.samples for u in self.tiles) / total
        except Exception as exc:  # reported by tick() in the main thread
            self.error = "%s: %s" % (type(exc).__name__, exc)
        finally:
            for t in self.tiles:
                if t.frame is not None:
                    t.frame.close()
                    t.frame = None
            self.renderer = None
            self.seconds = time.monotonic() - self.started
            self.done.set()

    def start(self, sync=False):
        if sync:
            self.run()
        else:
            self.thread = threading.Thread(target=self.run, name="synthpipe preview", daemon=True)
            self.thread.start()

    def cancel(self):
        self.cancelled.set()
        r = self.renderer
        if r is not None:
            r.cancel()

    # main thread ----------------------------------------------------------
    def image(self):
        img = bpy.data.images.get(IMAGE_NAME)
        if img is not None and tuple(img.size) != (self.width, self.height):
            bpy.data.images.remove(img)
            img = None
        if img is None:
            img = bpy.data.images.new(IMAGE_NAME, self.width, self.height, alpha=True,
                                      float_buffer=True)
        return img

    def update_image(self):
        img = self.image()
        with self.lock:
            img.pixels.foreach_set(self.sheet.reshape(-1))
            self.dirty = False
        img.update()
        return img

    def status(self):
        if self.error:
            return "failed: " + self.error
        if self.done.is_set():
            if self.cancelled.is_set():
                return "cancelled at %d spp" % self.level
            fx = self.report.get("effects")
            return "%d tiles, %d spp, %.1f s%s" % (len(self.tiles), self.levels[-1], self.seconds,
                                                  ", effects: " + fx if fx else "")
        return "rendering: %d spp pass, %d%%" % (self.level, int(100 * self.progress))


def _ascii(s):
    return s.encode("ascii", "replace").decode("ascii")


_job = None


def current_job():
    return _job


def _redraw():
    wm = getattr(bpy.context, "window_manager", None)
    for win in getattr(wm, "windows", ()) if wm else ():
        for area in win.screen.areas:
            if area.type in ('IMAGE_EDITOR', 'VIEW_3D'):
                area.tag_redraw()


def tick():
    """The timer: copy the sheet into the image; unregister when done."""
    global _job
    job = _job
    if job is None:
        return None
    if job.dirty:
        job.update_image()
    scene = getattr(bpy.context, "scene", None)
    p = _props(scene) if scene else None
    if p is not None:
        p.status = job.status()
    _redraw()
    if job.done.is_set():
        if job.dirty:
            job.update_image()
        if job.tmp:
            shutil.rmtree(job.tmp, ignore_errors=True)
        _job = None
        return None
    return 0.25


def start_preview(context, mode=None, sync=False):
    """Plan and start a preview render; returns the Job.  sync=True renders
    in the calling thread (tests, the command line) and finishes the image."""
    global _job, FONT_W, FONT_H
    sp = load_native(retry=True)
    FONT_W, FONT_H = sp.FONT_WIDTH, sp.FONT_HEIGHT
    if _job is not None and not _job.done.is_set():
        raise RuntimeError("a preview render is running: cancel it first")
    p = _props(context.scene)
    tile = int(p.tile_size) if p else 256
    spp = int(p.spp) if p else 16
    mode = mode or (p.mode if p else 'GRID')
    tmp = tempfile.mkdtemp(prefix="synthpipe-preview-")
    try:
        if mode == 'SCENARIO':
            plan = plan_scenario(context, tmp, p.scenario_path if p else "",
                                 int(p.scenario_index) if p else 0)
        else:
            from .properties import EFFECTS
            chosen = tuple(e for e in EFFECTS if e.upper() in p.effects) if p else ()
            plan = plan_grid(context, tmp, tile, chosen, float(p.effect_amount) if p else 0.5)
        job = Job(*plan[:6], spp=spp, report=plan[6], tmp=tmp)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    _job = job
    job.update_image()
    job.start(sync=sync)
    if sync:
        tick()
    elif not bpy.app.timers.is_registered(tick):
        bpy.app.timers.register(tick, first_interval=0.1)
    return job


def shutdown():
    """Cancel a running render and wait for it (add-on unregister, and at
    exit: the worker must not be inside the renderer when Python ends)."""
    global _job
    job = _job
    if job is not None:
        job.cancel()
        if job.thread is not None:
            job.thread.join(5)
        if job.tmp:
            shutil.rmtree(job.tmp, ignore_errors=True)
    _job = None
    try:
        if bpy.app.timers.is_registered(tick):
            bpy.app.timers.unregister(tick)
    except Exception:   # Blender is shutting down
        pass


atexit.register(shutdown)


# --- Blender classes -----------------------------------------------------------------------

class SYNTHPIPE_NativePreviewProps(bpy.types.PropertyGroup):
    mode: bpy.props.EnumProperty(
        name="Source",
        items=(('GRID', "Randomizer check", "The variants of the randomizer check (selected "
                "exported objects, preview count, seed and page)"),
               ('SCENARIO', "Scenario sample", "One sample of a scenario file")),
        default='GRID')
    tile_size: bpy.props.IntProperty(name="Tile size", default=256, min=32, max=2048,
                                     description="Pixels of a tile's side (grid mode)")
    spp: bpy.props.IntProperty(name="Samples", default=16, min=1, max=65536,
                               description="Samples per pixel of the last refinement pass")
    effects: bpy.props.EnumProperty(
        name="Effects",
        description="Procedural effects to show on the tiles (randomizer check mode), where the "
                    "database accepts them (the materials' and classes' effects); none: as before",
        items=EFFECT_ITEMS, options={'ENUM_FLAG'}, default=set())
    effect_amount: bpy.props.FloatProperty(
        name="Amount", default=0.5, min=0.0, max=1.0, subtype='FACTOR',
        description="The amount of every effect shown (0: nothing covered, 1: all it may cover); "
                    "the other effect parameters keep their defaults")
    scenario_path: bpy.props.StringProperty(name="Scenario", subtype='FILE_PATH',
                                            description="A scenario file (scenario mode)")
    scenario_index: bpy.props.IntProperty(name="Sample index", default=0, min=0,
                                          description="The sample to render (scenario mode)")
    status: bpy.props.StringProperty(name="Status", default="")


class SYNTHPIPE_OT_render_preview(bpy.types.Operator):
    """Render the randomizer check's variants (or a scenario sample) with synthpipe's own renderer into one contact-sheet image"""
    bl_idname = "synthpipe.render_preview"
    bl_label = "Render preview"
    bl_options = {'REGISTER'}

    def execute(self, context):
        try:
            load_native(retry=True)
        except ImportError as exc:
            self.report({'ERROR'}, str(exc))
            return {'CANCELLED'}
        try:
            job = start_preview(context)
        except (ValueError, RuntimeError, OSError) as exc:
            self.report({'ERROR'}, str(exc))
            return {'CANCELLED'}
        except Exception as exc:
            sp = load_native()
            if isinstance(exc, sp.Error):
                self.report({'ERROR'}, str(exc))
                return {'CANCELLED'}
            raise
        self.report({'INFO'}, "Rendering %d tile(s) into image '%s'" % (len(job.tiles), IMAGE_NAME))
        for area in context.screen.areas if context.screen else ():
            if area.type == 'IMAGE_EDITOR':
                area.spaces.active.image = job.image()
        return {'FINISHED'}


class SYNTHPIPE_OT_render_preview_cancel(bpy.types.Operator):
    """Stop the preview render (the image keeps the passes done)"""
    bl_idname = "synthpipe.render_preview_cancel"
    bl_label = "Cancel preview render"
    bl_options = {'REGISTER'}

    @classmethod
    def poll(cls, context):
        return _job is not None and not _job.done.is_set()

    def execute(self, context):
        if _job is not None:
            _job.cancel()
        return {'FINISHED'}


class SYNTHPIPE_PT_native_preview(bpy.types.Panel):
    """Render the randomizer check with synthpipe's renderer"""
    bl_label = "Render preview"
    bl_idname = "SYNTHPIPE_PT_native_preview"
    bl_space_type = 'VIEW_3D'
    bl_region_type = 'UI'
    bl_category = "synthpipe"

    def draw(self, context):
        layout = self.layout
        ok, msg = native_status()
        if not ok:
            col = layout.column(align=True)
            col.label(text="Native module not built", icon='ERROR')
            for line in ("Build: scripts/build.sh build", "(needs python3-dev), then use",
                         "build/addon/synthpipe as the add-on", "or copy build/python/",
                         "_synthpipe*.so into _native/"):
                col.label(text=line)
            return
        p = _props(context.scene)
        if p is None:
            layout.label(text="synthpipe properties are not registered", icon='ERROR')
            return
        layout.prop(p, "mode", expand=True)
        col = layout.column(align=True)
        if p.mode == 'SCENARIO':
            col.prop(p, "scenario_path")
            col.prop(p, "scenario_index")
        else:
            col.prop(p, "tile_size")
        col.prop(p, "spp")
        if p.mode != 'SCENARIO':
            box = layout.box()
            box.label(text="Effects" if p.effects else "Effects (none)")
            box.row(align=True).prop(p, "effects", expand=True)
            sub = box.row()
            sub.enabled = bool(p.effects)
            sub.prop(p, "effect_amount")
        job = _job
        row = layout.row(align=True)
        row.scale_y = 1.3
        if job is not None and not job.done.is_set():
            row.operator(SYNTHPIPE_OT_render_preview_cancel.bl_idname, text="Cancel", icon='CANCEL')
        else:
            row.operator(SYNTHPIPE_OT_render_preview.bl_idname, icon='RENDER_STILL')
        if p.status:
            layout.label(text=p.status)
        layout.label(text="Image: %s" % IMAGE_NAME, icon='IMAGE_DATA')


classes = (
    SYNTHPIPE_NativePreviewProps,
    SYNTHPIPE_OT_render_preview,
    SYNTHPIPE_OT_render_preview_cancel,
    SYNTHPIPE_PT_native_preview,
)

POINTERS = (
    (bpy.types.Scene, "synthpipe_native", SYNTHPIPE_NativePreviewProps),
)
