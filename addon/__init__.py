# SPDX-License-Identifier: GPL-3.0-or-later
"""synthpipe: the artist tool of the synthpipe pipeline (paper section 3.2).

Tag finished materials (universal: tags; targeted: targets; or both), prepare
models with dummy material slots naming tags or a target, preview random
assignments (the randomizer check, addon/preview.py) and export everything as
a synthpipe database folder (docs/format-database.md).

Installation and the headless command line: addon/README.md.  The compiled
native module _synthpipe (native/python, docs/python-module.md) is imported
lazily by native_preview.py when a preview render starts, never here: without
it the add-on loads and its "Render preview" panel says how to build it.
"""

bl_info = {
    "name": "synthpipe",
    "author": "synthpipe contributors",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "Properties > Material / Object / Scene > synthpipe",
    "description": "Tag materials, prepare models with dummy slots, preview random materials "
                   "and export a synthpipe materials database",
    "doc_url": "",
    "category": "Import-Export",
}

import importlib
import sys
import traceback

import bpy

from . import (properties, models, validate, nodes, meshio, export, prepare, importers,  # noqa: E402
               supports, ui, native_preview)

# Modules of the preview engineer: optional, a failure to import or register
# them is reported in the console and does not stop the add-on.
OPTIONAL_MODULES = ("sampling", "preview")

_registered = []   # classes actually registered, in order
_optional_errors = []  # (module, message) of the last register()


def _core_classes():
    return (properties.classes + nodes.classes + export.classes + prepare.classes
            + importers.classes + supports.classes + ui.classes + native_preview.classes)


def _pointers():
    return properties.POINTERS + native_preview.POINTERS


def _optional_classes():
    out = []
    _optional_errors.clear()
    for name in OPTIONAL_MODULES:
        try:
            mod = importlib.import_module("." + name, __package__)
        except ModuleNotFoundError as exc:
            if exc.name == "%s.%s" % (__package__, name):
                continue  # not written yet: nothing to report
            _optional_errors.append((name, traceback.format_exc()))
            continue
        except Exception:
            _optional_errors.append((name, traceback.format_exc()))
            continue
        cls = getattr(mod, "classes", ())
        out.append((name, tuple(cls)))
    return out


def register():
    if _registered:  # registered already (e.g. enabled twice): start from scratch
        unregister()
    for cls in _core_classes():
        bpy.utils.register_class(cls)
        _registered.append(cls)
    for id_type, attr, group in _pointers():
        setattr(id_type, attr, bpy.props.PointerProperty(type=group))
    importers.register()   # the glTF importer's numpy fix and the File > Import entry
    for name, group in _optional_classes():
        done = []
        try:
            for cls in group:
                bpy.utils.register_class(cls)
                done.append(cls)
        except Exception:
            for cls in reversed(done):
                try:
                    bpy.utils.unregister_class(cls)
                except Exception:
                    pass
            _optional_errors.append((name, traceback.format_exc()))
            continue
        _registered.extend(done)
    for name, msg in _optional_errors:
        print("synthpipe: the %s module could not be loaded; the add-on works without it:\n%s"
              % (name, msg), file=sys.stderr)


def unregister():
    native_preview.shutdown()  # a preview render still running: cancel and wait
    importers.unregister()
    for id_type, attr, _ in reversed(_pointers()):
        if hasattr(id_type, attr):
            try:
                delattr(id_type, attr)
            except (AttributeError, TypeError):
                pass
    while _registered:
        cls = _registered.pop()
        try:
            bpy.utils.unregister_class(cls)
        except RuntimeError:
            pass


def optional_errors():
    """(module, traceback) of the optional modules that failed in the last register()."""
    return list(_optional_errors)
