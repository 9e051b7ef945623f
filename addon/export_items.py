# SPDX-License-Identifier: GPL-3.0-or-later
"""The item files of an export: textures copied into ``textures/`` (``Files``),
``materials/<id>.xml`` (parameters or a node graph, nodes.py / graph.py),
``models/<id>.xml``, ``environments/<id>.xml`` and ``database.xml`` with its
classes (docs/format-database.md)."""

import os
import re

import numpy as np

from . import nodes
from .properties import effect_list, pool_list
from .dbfolder import ASSET_EXTS
from .export_errors import ExportError
from .xmlout import Src, XML_HEAD, attrs, num, nums


FORMAT_EXT = {'PNG': ".png", 'JPEG': ".jpg", 'OPEN_EXR': ".exr", 'OPEN_EXR_MULTILAYER': ".exr",
              'HDR': ".hdr", 'TARGA': ".tga", 'TARGA_RAW': ".tga", 'TIFF': ".tif", 'BMP': ".bmp",
              'WEBP': ".webp", 'JPEG2000': ".jp2"}


def _safe_name(name):
    name = re.sub(r"[^A-Za-z0-9_.\-]+", "_", os.path.basename(name)).strip("_") or "image"
    if name.startswith("."):
        name = "img" + name
    return name


class Files:
    """The planned files of the new database: relpath -> bytes or Src."""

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
            content = Src(path)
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


def scene_classes(scene, view, refdb):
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


def exporter_version():
    from . import bl_info
    return ".".join(str(x) for x in bl_info["version"])
