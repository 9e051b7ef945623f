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

import ctypes
import errno
import filecmp
import os
import re
import shutil
import subprocess
import sys
import tempfile
from xml.sax.saxutils import quoteattr

import bpy
import numpy as np

from . import meshio, models, nodes, validate
from .properties import effect_list, pool_list

ASSET_DIRS = ("textures", "meshes", "hdri")
ASSET_EXTS = {".png", ".jpg", ".jpeg", ".exr", ".hdr", ".tif", ".tiff", ".tga", ".bmp",
              ".webp", ".spm", ".j2c", ".jp2", ".cin", ".dpx"}
ITEM_DIRS = ("materials", "models", "environments")
SCOPE_DIRS = {"MATERIALS": "materials", "MODELS": "models", "ENVIRONMENTS": "environments"}
FORMAT_EXT = {'PNG': ".png", 'JPEG': ".jpg", 'OPEN_EXR': ".exr", 'OPEN_EXR_MULTILAYER': ".exr",
              'HDR': ".hdr", 'TARGA': ".tga", 'TARGA_RAW': ".tga", 'TIFF': ".tif", 'BMP': ".bmp",
              'WEBP': ".webp", 'JPEG2000': ".jp2"}

# Test hook: called as _write_hook(relpath, index, total) before each file is
# written into the new tree (raise from it to simulate an interruption).
_write_hook = None


class ExportError(Exception):
    """The export was refused (bad input) or its check failed; the database is untouched."""

    def __init__(self, message, problems=(), check_output=""):
        super().__init__(message)
        self.problems = list(problems)
        self.check_output = check_output

    def details(self):
        lines = [str(self)]
        lines += ["  " + str(p) for p in self.problems if p.severity == 'ERROR']
        if self.check_output:
            lines += ["  " + l for l in self.check_output.rstrip().splitlines()]
        return "\n".join(lines)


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


# --------------------------------------------------------------------------- formatting


def num(x):
    """Shortest decimal that reads back as the same 32-bit float (the format stores float32)."""
    f = np.float32(x)
    if f == 0 or not np.isfinite(f):
        return "0"
    return np.format_float_positional(f, unique=True, trim='-')


def nums(v):
    return " ".join(num(x) for x in v)


def attrs(pairs):
    return "".join(" %s=%s" % (k, quoteattr(str(v))) for k, v in pairs if v is not None)


XML_HEAD = '<?xml version="1.0" encoding="UTF-8"?>\n'


class _Src:
    """File content to copy from a path (instead of bytes in memory)."""
    __slots__ = ("path",)

    def __init__(self, path):
        self.path = path


# --------------------------------------------------------------------------- textures


def _safe_name(name):
    name = re.sub(r"[^A-Za-z0-9_.\-]+", "_", os.path.basename(name)).strip("_") or "image"
    if name.startswith("."):
        name = "img" + name
    return name


class _Files:
    """The planned files of the new database: relpath -> bytes or _Src."""

    def __init__(self):
        self.files = {}
        self._images = {}  # image name_full -> relpath

    def add(self, rel, content):
        self.files[rel] = content

    def image(self, image, folder, warnings):
        """The relpath of ``image`` inside the new database (added once per image)."""
        key = (folder, image.name_full)
        if key in self._images:
            return self._images[key]
        if image.packed_file is not None:
            base = os.path.basename(image.filepath_raw or image.filepath or "") or image.name
            stem, ext = os.path.splitext(_safe_name(base))
            if ext.lower() not in ASSET_EXTS:
                stem, ext = _safe_name(base), FORMAT_EXT.get(image.file_format, ".png")
            content = bytes(image.packed_file.data)
        else:
            path = nodes.image_path(image)
            if not os.path.isfile(path):
                raise ExportError("the file '%s' of image '%s' does not exist" % (path, image.name))
            if image.is_dirty:
                warnings.append("image '%s' has unsaved changes: the file on disk is exported"
                                % image.name)
            stem, ext = os.path.splitext(_safe_name(path))
            content = _Src(path)
        rel, n = "%s/%s%s" % (folder, stem, ext), 2
        taken = set(self._images.values())
        while rel in taken:
            rel = "%s/%s_%d%s" % (folder, stem, n, ext)
            n += 1
        self._images[key] = rel
        self.files[rel] = content
        return rel

    def derived(self, image, folder, suffix, make):
        """The relpath of a file made from ``image`` (``make()`` returns its bytes; added once
        per image and suffix), named after the image: e.g. a colour conversion."""
        key = (folder, image.name_full, suffix)
        if key in self._images:
            return self._images[key]
        stem = os.path.splitext(_safe_name(os.path.basename(image.filepath_raw or "")
                                           or image.name))[0]
        rel, n = "%s/%s%s" % (folder, stem, suffix), 2
        taken = set(self._images.values())
        while rel in taken:
            rel = "%s/%s_%d%s" % (folder, stem, n, suffix)
            n += 1
        self._images[key] = rel
        self.files[rel] = make()
        return rel


# --------------------------------------------------------------------------- items


def _clamp(name, value, lo, hi, what, warnings):
    v = float(value)
    c = min(max(v, lo), hi)
    if c != v:
        warnings.append("material '%s': %s %g clamped to %g" % (name, what, v, c))
    return c


_SCALAR_RANGES = {"metallic": (0, 1), "roughness": (0, 1), "specular": (0, 1),
                  "ior": (1, float("inf")), "transmission": (0, 1), "alpha": (0, 1)}
_ORDER = ("base_color", "metallic", "roughness", "specular", "ior", "transmission", "emission",
          "alpha", "normal")


def _texture_xml(files, tex, warnings):
    rel = files.image(tex.image, "textures", warnings)
    a = [("file", rel), ("colorspace", tex.colorspace)]
    if tuple(np.float32(tex.scale)) != (1.0, 1.0):
        a.append(("scale", nums(tex.scale)))
    if tuple(np.float32(tex.offset)) != (0.0, 0.0):
        a.append(("offset", nums(tex.offset)))
    if np.float32(tex.rotation) != 0.0:
        a.append(("rotation", num(tex.rotation)))
    return "<texture%s/>" % attrs(a)


def material_xml(info, params, files, warnings, graph=None):
    """The bytes of materials/<id>.xml for a MatInfo and its nodes.Param dict, or for its
    graph.Graph (docs/format-graph.md) when ``graph`` is given."""
    name = info.name
    head = [("id", info.id), ("name", name if name != info.id else None), ("kind", info.kind),
            ("tags", " ".join(info.tags) or None) if info.universal else ("tags", None),
            ("targets", " ".join(info.targets) or None) if info.targeted else ("targets", None),
            ("pool", pool_list(info.pool) or None)]
    lines = [XML_HEAD, "<material%s>\n" % attrs(head)]
    if graph is not None:
        from . import graph as graph_mod
        def image_rel(img, convert):
            if convert:
                return files.derived(img, "textures", ".linear.exr",
                                     lambda: graph_mod.linear_exr_bytes(img))
            return files.image(img, "textures", warnings)
        lines += graph_mod.graph_xml(graph, image_rel)
    for key in (() if graph is not None else _ORDER):
        p = params.get(key)
        if p is None:
            continue
        tex = _texture_xml(files, p.texture, warnings) if p.texture is not None else ""
        if key in ("base_color", "emission"):
            a = []
            val = None
            if p.value is not None:
                val = [_clamp(name, c, 0.0, float("inf"), key.replace("_", " "), warnings)
                       for c in p.value]
                if p.texture is not None and all(np.float32(c) == 1.0 for c in val):
                    val = None  # white: the texture as it is
            if key == "emission":
                strength = _clamp(name, p.strength or 0.0, 0.0, float("inf"),
                                  "emission strength", warnings)
                if p.texture is None and (strength == 0.0 or not any(val or [])):
                    continue  # emits nothing: leave the element out
                if val is not None:
                    a.append(("color", nums(val)))
                a.append(("strength", num(strength)))
            elif val is not None:
                a.append(("value", nums(val)))
        elif key == "normal":
            if p.texture is None:
                continue
            a = [("strength", num(_clamp(name, p.strength if p.strength is not None else 1.0,
                                         0.0, float("inf"), "normal strength", warnings)))]
        else:
            lo, hi = _SCALAR_RANGES[key]
            a = [] if p.texture is not None else [("value", num(_clamp(name, p.value, lo, hi,
                                                                         key, warnings)))]
        if tex:
            lines.append("  <%s%s>%s</%s>\n" % (key, attrs(a), tex, key))
        else:
            lines.append("  <%s%s/>\n" % (key, attrs(a)))
    if info.effects is not None:
        lines.append("  <effects%s/>\n" % attrs([("accept", info.effects)]))
    lines.append("</material>\n")
    return "".join(lines).encode("utf-8")


def model_xml(info, mesh_rel):
    head = [("id", info.id), ("name", info.name if info.name != info.id else None),
            ("class", info.cls), ("tags", " ".join(info.tags) or None),
            ("pool", pool_list(info.pool) or None)]
    lines = [XML_HEAD, "<model%s>\n" % attrs(head), "  <mesh%s/>\n" % attrs([("file", mesh_rel)])]
    for s in info.slots:
        if s.kind == 'TAGS':
            a = [("name", s.name), ("tags", " ".join(s.tags))]
        elif s.kind == 'TARGET':
            a = [("name", s.name), ("target", s.target)]
        else:
            a = [("name", s.name), ("material", s.material_id)]
        lines.append("  <slot%s/>\n" % attrs(a))
    for name, lo, hi, z in getattr(info, "supports", ()):
        lines.append("  <support%s/>\n" % attrs([("name", name), ("min", nums(lo)),
                                                  ("max", nums(hi)), ("z", num(z))]))
    lines.append("</model>\n")
    return "".join(lines).encode("utf-8")


def environment_xml(info, file_rel):
    a = [("id", info.id), ("name", info.name if info.name != info.id else None),
         ("file", file_rel), ("intensity", num(info.intensity)),
         ("tags", " ".join(info.tags) or None), ("pool", pool_list(info.pool) or None)]
    return (XML_HEAD + "<environment%s/>\n" % attrs(a)).encode("utf-8")


def database_xml(name, classes, meta):
    """database.xml for classes (name, id, effects list or None) and meta pairs."""
    lines = [XML_HEAD, "<database%s>\n" % attrs([("format", "1"), ("name", name)])]
    for cname, cid, effects in sorted(classes, key=lambda c: c[1]):
        lines.append("  <class%s/>\n" % attrs([("name", cname), ("id", str(cid)),
                                               ("effects", effects or None)]))
    for k, v in meta:
        lines.append("  <meta%s/>\n" % attrs([("key", k), ("value", v)]))
    lines.append("</database>\n")
    return "".join(lines).encode("utf-8")


def _classes(scene, view, refdb):
    """(name, id, effects) of database.xml: the scene's classes with their effects, then the
    classes the models use that the scene does not declare (id and effects of the reference
    database when it has them)."""
    declared = []
    seen = set()
    for c in scene.synthpipe.classes:
        n = c.name.strip()
        if n and n not in seen:
            declared.append((n, c.class_id, effect_list(c.effects)))
            seen.add(n)
    taken = {cid for _, cid, _ in declared}
    next_id = max(list(taken) + list(refdb.classes.values()) + [0]) + 1
    for n in sorted({m.cls for m in view.models if m.cls} - seen):
        cid = refdb.classes.get(n)
        if cid is None or cid in taken:
            cid = next_id
            next_id += 1
        declared.append((n, cid, refdb.class_effects.get(n)))
        taken.add(cid)
    return declared


def _version():
    from . import bl_info
    return ".".join(str(x) for x in bl_info["version"])


# --------------------------------------------------------------------------- old tree


def _safe_rel(rel):
    if not rel or rel.startswith("/") or "\\" in rel or ":" in rel:
        return False
    parts = rel.split("/")
    return all(p not in ("", ".", "..") for p in parts)


def _list_tree(root):
    """relpath -> 'file' | 'link' for every file and symlink under root (not following links)."""
    out = {}
    if not os.path.isdir(root):
        return out
    for dirpath, dirnames, filenames in os.walk(root, followlinks=False):
        reldir = os.path.relpath(dirpath, root)
        reldir = "" if reldir == "." else reldir.replace(os.sep, "/") + "/"
        for d in list(dirnames):
            if os.path.islink(os.path.join(dirpath, d)):
                out[reldir + d] = 'link'
                dirnames.remove(d)
        for f in filenames:
            full = os.path.join(dirpath, f)
            out[reldir + f] = 'link' if os.path.islink(full) else 'file'
    return out


def _managed(rel):
    """True for the paths the exporter owns (rebuilt from the file, not carried over)."""
    if rel == "database.xml":
        return True
    parts = rel.split("/")
    if len(parts) == 2 and parts[0] in ITEM_DIRS and parts[1].endswith(".xml"):
        return True
    if parts[0] in ASSET_DIRS and os.path.splitext(rel)[1].lower() in ASSET_EXTS:
        return True
    return ".tmp-" in parts[-1]


def _same_bytes(content, old_path):
    try:
        st = os.lstat(old_path)
    except OSError:
        return False
    if not os.path.isfile(old_path) or os.path.islink(old_path):
        return False
    if isinstance(content, _Src):
        if os.path.abspath(content.path) == os.path.abspath(old_path):
            return True
        try:
            return os.path.getsize(content.path) == st.st_size and \
                filecmp.cmp(content.path, old_path, shallow=False)
        except OSError:
            return False
    if st.st_size != len(content):
        return False
    with open(old_path, "rb") as f:
        return f.read() == content


def _pid_alive(pid):
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _siblings(db_dir, kind):
    """[(path, pid)] of DIR.new-PID-* or DIR.old-PID-* beside db_dir."""
    parent, base = os.path.split(db_dir)
    pat = re.compile(re.escape(base) + r"\.%s-(\d+)-" % kind)
    out = []
    try:
        for e in os.listdir(parent):
            m = pat.match(e)
            if m:
                out.append((os.path.join(parent, e), int(m.group(1))))
    except OSError:
        pass
    return out


def _recover(db_dir, log):
    """Undo what an interrupted export left beside db_dir."""
    if not os.path.lexists(db_dir):
        olds = [p for p, pid in _siblings(db_dir, "old") if not _pid_alive(pid)]
        if olds:
            olds.sort(key=lambda p: os.path.getmtime(p))
            os.rename(olds[-1], db_dir)
            log("synthpipe: restored %s from %s (an export was interrupted)" % (db_dir, olds[-1]))
    for kind in ("new", "old"):
        for p, pid in _siblings(db_dir, kind):
            if not _pid_alive(pid):
                shutil.rmtree(p, ignore_errors=True)


_RENAME_EXCHANGE = 2
_AT_FDCWD = -100


def _exchange(a, b):
    """Atomically swap two paths with renameat2(RENAME_EXCHANGE); False if unsupported."""
    if not sys.platform.startswith("linux"):
        return False
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        fn = libc.renameat2
    except (OSError, AttributeError):
        return False
    fn.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint]
    fn.restype = ctypes.c_int
    if fn(_AT_FDCWD, os.fsencode(a), _AT_FDCWD, os.fsencode(b), _RENAME_EXCHANGE) == 0:
        return True
    err = ctypes.get_errno()
    if err in (errno.EINVAL, errno.ENOSYS, errno.ENOTSUP, errno.EOPNOTSUPP):
        return False
    raise OSError(err, "cannot swap %s and %s: %s" % (a, b, os.strerror(err)))


def _fsync_dir(path):
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def _swap(new_dir, db_dir, log):
    if not os.path.lexists(db_dir):
        os.rename(new_dir, db_dir)
    elif _exchange(new_dir, db_dir):
        shutil.rmtree(new_dir, ignore_errors=True)  # new_dir now holds the old tree
    else:
        parent, base = os.path.split(db_dir)
        old = tempfile.mkdtemp(prefix="%s.old-%d-" % (base, os.getpid()), dir=parent)
        os.rmdir(old)
        os.rename(db_dir, old)
        os.rename(new_dir, db_dir)
        shutil.rmtree(old, ignore_errors=True)
    _fsync_dir(os.path.dirname(db_dir))


# --------------------------------------------------------------------------- the CLI check


def find_cli(explicit=None, scene=None):
    """The synthpipe program: explicit path, Scene.synthpipe.cli_path, $SYNTHPIPE_CLI, PATH."""
    cands = [explicit]
    if scene is not None and scene.synthpipe.cli_path:
        cands.append(bpy.path.abspath(scene.synthpipe.cli_path))
    cands += [os.environ.get("SYNTHPIPE_CLI"), shutil.which("synthpipe")]
    for c in cands:
        if c and os.path.isfile(c) and os.access(c, os.X_OK):
            return os.path.abspath(c)
        if c and c is explicit:
            raise ExportError("the synthpipe program '%s' does not exist or is not executable"
                              % c)
    return None


def run_check(cli, db_dir, shown_dir=None):
    """(status, output) of `synthpipe check --db db_dir`, db_dir shown as shown_dir."""
    try:
        r = subprocess.run([cli, "check", "--db", db_dir], stdout=subprocess.PIPE,
                           stderr=subprocess.STDOUT, timeout=600)
    except (OSError, subprocess.TimeoutExpired) as exc:
        return 1, "cannot run %s: %s" % (cli, exc)
    text = r.stdout.decode("utf-8", "replace")
    if shown_dir:
        text = text.replace(db_dir, shown_dir)
    return r.returncode, text


# --------------------------------------------------------------------------- export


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
    """The files of the new database: dict relpath -> bytes or _Src."""
    files = _Files()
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
    old = _list_tree(db_dir)
    # kinds out of scope: the old items and what they reference
    for kind, folder in SCOPE_DIRS.items():
        if kind in scope:
            continue
        items = {"materials": refdb.materials, "models": refdb.models,
                 "environments": refdb.environments}[folder]
        for rel in old:
            parts = rel.split("/")
            if len(parts) == 2 and parts[0] == folder and parts[1].endswith(".xml"):
                files.files.setdefault(rel, _Src(os.path.join(db_dir, rel)))
        for d in items:
            for ref in d["refs"]:
                if _safe_rel(ref) and old.get(ref) == 'file':
                    files.files.setdefault(ref, _Src(os.path.join(db_dir, ref)))
    # everything that is not the exporter's
    for rel, what in old.items():
        if not _managed(rel):
            files.files.setdefault(rel, _Src(os.path.join(db_dir, rel)))
    classes = _classes(scene, view, refdb)
    meta = [(k, v) for k, v in refdb.meta if k not in ("exporter", "source")]
    meta.append(("exporter", "synthpipe Blender add-on %s" % _version()))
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
    if old_kind == 'link' and isinstance(content, _Src) and \
            os.path.abspath(content.path) == os.path.abspath(old_path):
        os.symlink(os.readlink(old_path), new_path)
        return
    if unchanged:
        try:
            os.link(old_path, new_path, follow_symlinks=False)
        except OSError:
            shutil.copy2(old_path, new_path)
        return
    if isinstance(content, _Src):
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
    scope = set(validate.scene_scope(scene) if scope is None else scope)
    if not scope <= set(validate.SCOPES):
        raise ExportError("unknown export scope %s" % sorted(scope - set(validate.SCOPES)))
    check = sp.run_check if check is None else check
    allow_unsupported = sp.allow_unsupported if allow_unsupported is None else allow_unsupported
    result = ExportResult(db_dir)

    parent = os.path.dirname(db_dir)
    if not os.path.isdir(parent):
        raise ExportError("the parent folder of %s does not exist" % db_dir)
    _recover(db_dir, log)
    if os.path.lexists(db_dir):
        if not os.path.isdir(db_dir):
            raise ExportError("%s exists and is not a folder" % db_dir)
        if os.listdir(db_dir) and not os.path.isfile(os.path.join(db_dir, "database.xml")):
            raise ExportError("%s is not empty and has no database.xml: refusing to replace a "
                              "folder that is not a synthpipe database" % db_dir)

    refdb = validate.read_db(db_dir)
    view = validate.collect(scene, scope, refdb)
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
        status[rel] = _same_bytes(files[rel], os.path.join(db_dir, rel)) if rel in old else False
        if old.get(rel) == 'link' and isinstance(files[rel], _Src):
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
        _swap(new_dir, db_dir, log)
    except BaseException:
        shutil.rmtree(new_dir, ignore_errors=True)
        raise
    return result


# --------------------------------------------------------------------------- operator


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
