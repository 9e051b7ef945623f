# SPDX-License-Identifier: GPL-3.0-or-later
"""Export a .blend file's content as a synthpipe database folder.

``export_database(scene, db_dir, ...)`` writes docs/format-database.md:

- ``database.xml``: the Scene's classes (Scene.synthpipe.classes) plus every
  class an exported model uses (an undeclared class keeps the id it has in the
  existing database, else gets the next free id); meta ``exporter`` and
  ``source`` (the .blend name), other meta entries of the existing file kept;
- ``materials/<id>.xml``: every FINISHED material with users (nodes.py reads
  its node tree), textures copied to ``textures/`` (packed images written
  from their packed data);
- ``models/<id>.xml`` + ``meshes/<id>.spm``: every object of the scene
  marked for export with its parts (children, collection instances) in model
  space (models.py, meshio.py); models whose meshes have the same bytes share
  the file of the first of them (in id order);
- ``environments/<id>.xml`` + ``hdri/<file>``: every world (with users)
  whose node tree has an Environment Texture.

Atomic: the new database is built beside the old one, in
``DIR.new-PID-XXXX``, checked with ``synthpipe check`` when the program is
found, and then swapped in: atomically with renameat2(RENAME_EXCHANGE) where
the system has it, else by renaming DIR to ``DIR.old-PID-XXXX`` and the new
tree to DIR; the old tree is then removed.  An export that fails or is
interrupted before the swap leaves DIR untouched (at worst a stray
``DIR.new-*``, removed by the next export).  If a crash falls between the two
renames of the fallback, the next export renames ``DIR.old-*`` back first.

Incremental: every file of the new tree whose bytes equal the existing file
at the same path is not rewritten; the existing file is hard-linked into the
new tree (copied with its times when hard links are not possible), so its
bytes, inode and modification time stay as they were.  When no file changes
and none disappears, nothing is written at all (the folder is not touched).

Kept from the existing database: the item files of kinds left out of the
export scope (e.g. models and environments with only_materials) and the files
they reference, and every file that is not the exporter's: anything outside
``database.xml``, ``materials/*.xml``, ``models/*.xml``, ``environments/*.xml``
and the image and mesh files under ``textures/``, ``meshes/`` and ``hdri/``
(so README, LICENSE and notes stay).  Image and mesh files there that the new
database does not reference are dropped.
"""

import os
import shutil
import tempfile

import bpy

from . import dbview, meshio, models, nodes, reference, validate
from .check_cli import find_cli, run_check
from .dbfolder import ITEM_DIRS, list_tree, managed, recover, safe_rel, same_bytes, swap
from .export_errors import ExportError
from .export_items import (Files, database_xml, environment_xml, exporter_version, material_xml,
                           model_xml, scene_classes)
from .xmlout import Src


SCOPE_DIRS = {"MATERIALS": "materials", "MODELS": "models", "ENVIRONMENTS": "environments"}


# Test hook: called as _write_hook(relpath, index, total) before each file is
# written into the new tree (raise from it to simulate an interruption).
_write_hook = None


class ExportResult:
    def __init__(self, db_dir):
        self.db_dir = db_dir
        self.written = []      # relpaths whose bytes are new or changed
        self.unchanged = []    # relpaths kept byte-identical (hard-linked or untouched)
        self.removed = []      # relpaths of the old database that are gone
        self.up_to_date = False
        self.warnings = []     # str
        self.counts = {}       # materials, models, environments, classes
        self.check_status = None   # None: not run; else the exit status
        self.check_output = ""
        self.check_program = None
        self.check_requested = False

    def summary(self):
        c = self.counts
        s = "%d materials, %d models, %d environments, %d classes -> %s: " % (
            c.get("materials", 0), c.get("models", 0), c.get("environments", 0),
            c.get("classes", 0), self.db_dir)
        if self.up_to_date:
            s += "up to date (nothing written)"
        else:
            s += "%d files written, %d unchanged, %d removed" % (
                len(self.written), len(self.unchanged), len(self.removed))
        if self.check_status is None:
            s += "; not checked (synthpipe program not found)" if self.check_requested \
                else "; not checked"
        elif self.check_status == 0:
            s += "; synthpipe check: ok"
        if self.warnings:
            s += "; %d warnings" % len(self.warnings)
        return s


def _scene_of(arg):
    if isinstance(arg, bpy.types.Scene):
        return arg
    scene = getattr(arg, "scene", None)
    if scene is None:
        raise TypeError("export_database needs a Scene or a Context")
    return scene


def _depsgraph(scene):
    if bpy.context.scene == scene:
        return bpy.context.evaluated_depsgraph_get()
    dg = scene.view_layers[0].depsgraph
    dg.update()
    return dg


def plan(scene, db_dir, scope, refdb, view, allow_unsupported, name, result):
    """The files of the new database: dict relpath -> bytes or Src."""
    files = Files()
    w = result.warnings
    if 'MATERIALS' in scope:
        for info in view.materials:
            ex = view.analyses.get(info.material.name) or nodes.material_export(info.material)
            if ex.kind == 'GRAPH':
                for i in ex.graph.unsupported():
                    w.append("material '%s': %s: dropped (recorded as <dropped>)"
                             % (info.name, i.message))
                files.add("materials/%s.xml" % info.id,
                          material_xml(info, {}, files, w, graph=ex.graph))
                continue
            files.add("materials/%s.xml" % info.id,
                      material_xml(info, dict(ex.analysis.params), files, w))
    if 'MODELS' in scope:
        dg = _depsgraph(scene) if view.models else None
        shared = {}   # .spm bytes -> relpath: models with the same mesh share one file
        for info in view.models:
            uv = models.slot_uv_reasons(view, info)
            try:
                pos, nrm, uvs, idx, slots = models.model_arrays(
                    info.obj, dg, len(info.slots), w, needs_uv=uv.get)
            except (models.ModelError, meshio.MeshError) as exc:
                raise ExportError("object '%s': %s" % (info.name, exc)) from None
            data = meshio.spm_bytes(pos, idx, slots, len(info.slots), nrm, uvs)
            mesh_rel = shared.get(data)
            if mesh_rel is None:
                mesh_rel = shared[data] = "meshes/%s.spm" % info.id
                files.add(mesh_rel, data)
            files.add("models/%s.xml" % info.id, model_xml(info, mesh_rel))
    if 'ENVIRONMENTS' in scope:
        for info in view.environments:
            rel = files.image(info.image, "hdri", w)
            files.add("environments/%s.xml" % info.id, environment_xml(info, rel))
    old = list_tree(db_dir)
    # kinds out of scope: the old items and what they reference
    for kind, folder in SCOPE_DIRS.items():
        if kind in scope:
            continue
        items = {"materials": refdb.materials, "models": refdb.models,
                 "environments": refdb.environments}[folder]
        for rel in old:
            parts = rel.split("/")
            if len(parts) == 2 and parts[0] == folder and parts[1].endswith(".xml"):
                files.files.setdefault(rel, Src(os.path.join(db_dir, rel)))
        for d in items:
            for ref in d["refs"]:
                if safe_rel(ref) and old.get(ref) == 'file':
                    files.files.setdefault(ref, Src(os.path.join(db_dir, ref)))
    # everything that is not the exporter's
    for rel, what in old.items():
        if not managed(rel):
            files.files.setdefault(rel, Src(os.path.join(db_dir, rel)))
    classes = scene_classes(scene, view, refdb)
    meta = [(k, v) for k, v in refdb.meta if k not in ("exporter", "source")]
    meta.append(("exporter", "synthpipe Blender add-on %s" % exporter_version()))
    if bpy.data.filepath:
        meta.append(("source", os.path.basename(bpy.data.filepath)))
    dbname = name or scene.synthpipe.db_name.strip() or refdb.name or \
        os.path.basename(db_dir) or "synthpipe"
    files.add("database.xml", database_xml(dbname, classes, meta))
    result.counts = dict(
        materials=len(view.materials) if 'MATERIALS' in scope else len(refdb.materials),
        models=len(view.models) if 'MODELS' in scope else len(refdb.models),
        environments=len(view.environments) if 'ENVIRONMENTS' in scope
        else len(refdb.environments),
        classes=len(classes))
    return files.files, old


def _place(content, old_kind, old_path, new_path, unchanged):
    """Put one file into the new tree: link the old one if unchanged, else write it."""
    os.makedirs(os.path.dirname(new_path), exist_ok=True)
    if old_kind == 'link' and isinstance(content, Src) and \
            os.path.abspath(content.path) == os.path.abspath(old_path):
        os.symlink(os.readlink(old_path), new_path)
        return
    if unchanged:
        try:
            os.link(old_path, new_path, follow_symlinks=False)
        except OSError:
            shutil.copy2(old_path, new_path)
        return
    if isinstance(content, Src):
        shutil.copyfile(content.path, new_path)
        return
    with open(new_path, "xb") as f:
        f.write(content)
        f.flush()
        os.fsync(f.fileno())


def export_database(scene, db_dir, scope=None, cli=None, check=None, allow_unsupported=None,
                    name=None, log=print):
    """Export ``scene`` (a Scene or a Context) and its file's materials and worlds to the
    database folder ``db_dir``; returns an ExportResult, raises ExportError (bad input,
    failed check: the database is left as it was) or OSError (I/O).

    scope: a set of 'MATERIALS', 'MODELS', 'ENVIRONMENTS' (default: the Scene's
    export toggles); cli: path of the synthpipe program (default: find_cli());
    check: run `synthpipe check` on the new tree before swapping it in (default:
    Scene.synthpipe.run_check); allow_unsupported: export graph materials without
    their unsupported nodes (each dropped with a warning and a <dropped> element,
    docs/format-graph.md) instead of refusing (default: the Scene's setting);
    name: the database name.
    """
    scene = _scene_of(scene)
    sp = scene.synthpipe
    if not db_dir:
        raise ExportError("no database folder given (Scene > synthpipe > Database)")
    db_dir = os.path.realpath(os.path.abspath(bpy.path.abspath(db_dir))).rstrip(os.sep)
    scope = set(dbview.scene_scope(scene) if scope is None else scope)
    if not scope <= set(dbview.SCOPES):
        raise ExportError("unknown export scope %s" % sorted(scope - set(dbview.SCOPES)))
    check = sp.run_check if check is None else check
    allow_unsupported = sp.allow_unsupported if allow_unsupported is None else allow_unsupported
    result = ExportResult(db_dir)

    parent = os.path.dirname(db_dir)
    if not os.path.isdir(parent):
        raise ExportError("the parent folder of %s does not exist" % db_dir)
    recover(db_dir, log)
    if os.path.lexists(db_dir):
        if not os.path.isdir(db_dir):
            raise ExportError("%s exists and is not a folder" % db_dir)
        if os.listdir(db_dir) and not os.path.isfile(os.path.join(db_dir, "database.xml")):
            raise ExportError("%s is not empty and has no database.xml: refusing to replace a "
                              "folder that is not a synthpipe database" % db_dir)

    refdb = reference.read_db(db_dir)
    view = dbview.collect(scene, scope, refdb)
    probs = validate.find_problems(view)
    blocking = [p for p in probs if p.severity == 'ERROR'
                and not (allow_unsupported and p.code == 'UNSUPPORTED_NODE')]
    result.warnings += [str(p) for p in probs if p not in blocking and p.severity == 'WARNING']
    if blocking:
        raise ExportError("%d problem%s stop the export to %s" % (
            len(blocking), "s" if len(blocking) > 1 else "", db_dir), blocking)
    program = find_cli(cli, scene) if check else None
    result.check_program = program
    result.check_requested = bool(check)

    files, old = plan(scene, db_dir, scope, refdb, view, allow_unsupported, name, result)
    status = {}
    for rel in sorted(files):
        status[rel] = same_bytes(files[rel], os.path.join(db_dir, rel)) if rel in old else False
        if old.get(rel) == 'link' and isinstance(files[rel], Src):
            status[rel] = True
    result.unchanged = sorted(r for r, same in status.items() if same)
    result.written = sorted(r for r, same in status.items() if not same)
    result.removed = sorted(r for r in old if r not in files)

    if not result.written and not result.removed:
        result.up_to_date = True
        if program:
            result.check_status, result.check_output = run_check(program, db_dir)
            if result.check_status != 0:
                raise ExportError("synthpipe check failed on the unchanged database %s" % db_dir,
                                  check_output=result.check_output)
        return result

    base = os.path.basename(db_dir)
    new_dir = tempfile.mkdtemp(prefix="%s.new-%d-" % (base, os.getpid()), dir=parent)
    try:
        if os.path.isdir(db_dir):
            os.chmod(new_dir, os.stat(db_dir).st_mode & 0o7777)
        else:
            umask = os.umask(0)
            os.umask(umask)
            os.chmod(new_dir, 0o777 & ~umask)
        for d in ITEM_DIRS:
            os.makedirs(os.path.join(new_dir, d), exist_ok=True)
        order = sorted(files)
        for i, rel in enumerate(order):
            if _write_hook is not None:
                _write_hook(rel, i, len(order))
            _place(files[rel], old.get(rel), os.path.join(db_dir, rel),
                   os.path.join(new_dir, *rel.split("/")), status[rel])
        if program:
            result.check_status, result.check_output = run_check(program, new_dir, db_dir)
            if result.check_status != 0:
                raise ExportError("synthpipe check failed: the new database was not installed "
                                  "and %s is unchanged" % db_dir,
                                  check_output=result.check_output)
        swap(new_dir, db_dir, log)
    except BaseException:
        shutil.rmtree(new_dir, ignore_errors=True)
        raise
    return result


class SYNTHPIPE_OT_export(bpy.types.Operator):
    """Export the materials, models and environments to the database folder (atomic, incremental), then check it with synthpipe"""
    bl_idname = "synthpipe.export"
    bl_label = "Export Database"
    bl_options = {'REGISTER'}

    directory: bpy.props.StringProperty(
        name="Database", subtype='DIR_PATH',
        description="Database folder (empty: Scene > synthpipe > Database)")

    def execute(self, context):
        scene = context.scene
        target = self.directory or scene.synthpipe.db_path
        try:
            result = export_database(scene, target)
        except ExportError as exc:
            print(exc.details())
            for p in exc.problems[:8]:
                self.report({'ERROR'}, str(p))
            if exc.check_output:
                for line in exc.check_output.strip().splitlines()[:8]:
                    self.report({'ERROR'}, line)
            self.report({'ERROR'}, str(exc))
            return {'CANCELLED'}
        except OSError as exc:
            self.report({'ERROR'}, "export failed: %s" % exc)
            return {'CANCELLED'}
        for wmsg in result.warnings:
            print("synthpipe: warning:", wmsg)
        if result.check_output:
            print(result.check_output.rstrip())
        if result.warnings:
            self.report({'WARNING'}, "%d warnings (see the console); %s"
                        % (len(result.warnings), result.summary()))
        self.report({'INFO'}, result.summary())
        print("synthpipe:", result.summary())
        return {'FINISHED'}


class SYNTHPIPE_OT_validate(bpy.types.Operator):
    """List every problem of the export in the console and the info bar"""
    bl_idname = "synthpipe.validate"
    bl_label = "Check Problems"

    def execute(self, context):
        probs = validate.problems(context.scene)
        for p in probs:
            print("synthpipe: %s: %s" % (p.severity.lower(), p))
        n = len(validate.errors(probs))
        if probs:
            for p in probs[:8]:
                self.report({'ERROR' if p.severity == 'ERROR' else 'WARNING'}, str(p))
        self.report({'INFO'}, "%d errors, %d warnings" % (n, len(probs) - n))
        return {'FINISHED'}


classes = (SYNTHPIPE_OT_export, SYNTHPIPE_OT_validate)
