# SPDX-License-Identifier: GPL-3.0-or-later
"""Importing models: the glTF importer of Blender 3.4 on numpy >= 1.24, and a file importer.

The glTF 2.0 importer bundled with Blender 3.4 uses ``numpy.bool``, an alias that
numpy 1.24 removed (Debian 12's Blender runs on the system numpy 1.24), so every
glTF import with a mesh fails with ``AttributeError: module 'numpy' has no
attribute 'bool'``.  While the synthpipe add-on is enabled:

- *File > Import > glTF 2.0* works: the add-on wraps the importer's ``execute``
  so that, for the duration of the import only, ``numpy.bool`` is the builtin
  ``bool`` (what the alias was); afterwards numpy is exactly as before (the
  attribute is removed again).  Nothing else is changed, and nothing is done when
  numpy still has the alias (older numpy, or numpy 2, which has it again).
- *File > Import > glTF 2.0 for synthpipe (.glb/.gltf)* (``synthpipe.import_gltf``)
  does the same import with the compatibility applied around it, independently
  of the order in which add-ons were enabled, and can run *Prepare Model* on
  what it imported.

``import_file(path)`` imports a model file by its extension (glTF, OBJ,
Collada, FBX, STL, PLY) and returns the new objects (cli.py prepare --import).
"""

import contextlib
import os
import warnings

import bpy
import numpy

_MISSING = object()


def numpy_needs_bool_alias():
    """True when ``numpy.bool`` is missing (numpy 1.24 to 1.26)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            numpy.bool  # noqa: B018  (numpy 1.24 - 1.26 raise AttributeError)
            return False
        except AttributeError:
            return True


@contextlib.contextmanager
def numpy_bool_alias():
    """``numpy.bool`` = ``bool`` inside the block when numpy lacks it; restored after."""
    added = False
    if numpy_needs_bool_alias():
        numpy.bool = bool
        added = True
    try:
        yield added
    finally:
        if added and numpy.__dict__.get("bool", _MISSING) is bool:
            del numpy.bool


# --------------------------------------------------------------------------- the menu importer

def _gltf_class():
    return getattr(bpy.types, "IMPORT_SCENE_OT_gltf", None)


def _wrapped(fn):
    def execute(self, context):
        with numpy_bool_alias():
            return fn(self, context)
    execute._synthpipe_original = fn
    return execute


def install_gltf_fix():
    """Wrap the glTF importer's execute (idempotent).  True when it is wrapped."""
    cls = _gltf_class()
    if cls is None or not hasattr(cls, "execute"):
        return False
    if getattr(cls.execute, "_synthpipe_original", None) is None:
        cls.execute = _wrapped(cls.execute)
    return True


def remove_gltf_fix():
    cls = _gltf_class()
    if cls is not None and getattr(cls.execute, "_synthpipe_original", None) is not None:
        cls.execute = cls.execute._synthpipe_original


@bpy.app.handlers.persistent
def _on_load(*_args):
    install_gltf_fix()


def _retry_install():
    # the glTF add-on may be enabled after this one (startup order): try again once
    install_gltf_fix()
    return None


# --------------------------------------------------------------------------- importing


def gltf_import(filepath, **options):
    """bpy.ops.import_scene.gltf with the numpy compatibility; returns the new objects."""
    if not hasattr(bpy.ops.import_scene, "gltf") or _gltf_class() is None:
        raise RuntimeError("the glTF 2.0 importer add-on (io_scene_gltf2) is not enabled: "
                           "Edit > Preferences > Add-ons > glTF 2.0")
    before = set(bpy.data.objects)
    with numpy_bool_alias():
        r = bpy.ops.import_scene.gltf(filepath=filepath, **options)
    if 'FINISHED' not in r:
        raise RuntimeError("the glTF importer failed on %s" % filepath)
    return [o for o in bpy.data.objects if o not in before]


_IMPORTERS = {
    ".obj": ("wm", "obj_import"), ".dae": ("wm", "collada_import"),
    ".fbx": ("import_scene", "fbx"), ".stl": ("import_mesh", "stl"),
    ".ply": ("import_mesh", "ply"),
}


def import_file(filepath):
    """Import a model file by its extension; returns the new objects (name order)."""
    ext = os.path.splitext(filepath)[1].lower()
    if not os.path.isfile(filepath):
        raise RuntimeError("%s: no such file" % filepath)
    if ext in (".glb", ".gltf"):
        new = gltf_import(filepath)
    elif ext in _IMPORTERS:
        mod, fn = _IMPORTERS[ext]
        op = getattr(getattr(bpy.ops, mod), fn, None)
        if op is None:
            raise RuntimeError("%s: the importer for %s files is not available" % (filepath, ext))
        before = set(bpy.data.objects)
        r = op(filepath=filepath)
        if 'FINISHED' not in r:
            raise RuntimeError("the %s importer failed on %s" % (ext, filepath))
        new = [o for o in bpy.data.objects if o not in before]
    else:
        raise RuntimeError("%s: unknown model file type '%s' (glb, gltf, obj, dae, fbx, stl, "
                           "ply)" % (filepath, ext))
    return sorted(new, key=lambda o: o.name)


class SYNTHPIPE_OT_import_gltf(bpy.types.Operator):
    """Import a glTF 2.0 model (.glb/.gltf) with Blender's importer, made to work with numpy 1.24, and optionally prepare it as a model"""
    bl_idname = "synthpipe.import_gltf"
    bl_label = "Import glTF 2.0 (synthpipe)"
    bl_options = {'REGISTER', 'UNDO'}

    filepath: bpy.props.StringProperty(subtype='FILE_PATH')
    filter_glob: bpy.props.StringProperty(default="*.glb;*.gltf", options={'HIDDEN'})
    prepare: bpy.props.BoolProperty(
        name="Prepare Model", default=False,
        description="Run Prepare Model on the imported objects (apply transforms, origin at the "
                    "bottom centre, size check, mark for export)")

    def invoke(self, context, event):
        context.window_manager.fileselect_add(self)
        return {'RUNNING_MODAL'}

    def execute(self, context):
        try:
            new = gltf_import(self.filepath)
        except (RuntimeError, AttributeError) as exc:
            self.report({'ERROR'}, str(exc))
            return {'CANCELLED'}
        self.report({'INFO'}, "Imported %d objects from %s" % (len(new),
                                                              os.path.basename(self.filepath)))
        if self.prepare and new:
            from . import prepare
            roots, log = prepare.prepare_model(context, new)
            for line in log:
                print("synthpipe: prepare: " + line)
            self.report({'INFO'}, "Prepared %s (details in the console)"
                        % ", ".join(r.name for r in roots))
        return {'FINISHED'}


def _menu(self, context):
    self.layout.operator(SYNTHPIPE_OT_import_gltf.bl_idname,
                         text="glTF 2.0 for synthpipe (.glb/.gltf)")


classes = (SYNTHPIPE_OT_import_gltf,)


def register():
    install_gltf_fix()
    bpy.types.TOPBAR_MT_file_import.append(_menu)
    if _on_load not in bpy.app.handlers.load_post:
        bpy.app.handlers.load_post.append(_on_load)
    if not bpy.app.background:
        bpy.app.timers.register(_retry_install, first_interval=1.0)


def unregister():
    remove_gltf_fix()
    try:
        bpy.types.TOPBAR_MT_file_import.remove(_menu)
    except (ValueError, RuntimeError):
        pass
    if _on_load in bpy.app.handlers.load_post:
        bpy.app.handlers.load_post.remove(_on_load)
    if bpy.app.timers.is_registered(_retry_install):
        bpy.app.timers.unregister(_retry_install)
