# SPDX-License-Identifier: GPL-3.0-or-later
"""The reference database (Scene.synthpipe.db_path): what the add-on needs of
an existing database folder, read-only with xml.etree.ElementTree through
safexml, cached by its files' sizes and modification times."""

import os
import time

import bpy

from .safexml import XMLRefused, parse_xml_file, tokens


class RefDB:
    """What the add-on needs of an existing database folder (read-only)."""

    def __init__(self, path):
        self.path = path
        self.exists = False
        self.errors = []
        self.name = None
        self.classes = {}       # name -> id
        self.class_effects = {}  # name -> effects attribute (None: absent)
        self.meta = []          # (key, value) in file order
        self.materials = []     # dicts: id, name, kind, tags, targets, pool, effects, file, refs
        self.models = []        # dicts: id, class, tags, pool, slots [(name, kind, value)], file, refs
        self.environments = []  # dicts: id, tags, pool, file, refs

    def tags(self):
        return sorted({t for m in self.materials for t in m["tags"]}
                      | {t for mo in self.models for (_, k, v) in mo["slots"] if k == "tags"
                         for t in v.split()})

    def targets(self):
        return sorted({t for m in self.materials for t in m["targets"]}
                      | {v for mo in self.models for (_, k, v) in mo["slots"] if k == "target"})

    def model_tags(self):
        return sorted({t for mo in self.models for t in mo["tags"]})


def _item_files(root, folder):
    d = os.path.join(root, folder)
    try:
        entries = sorted(os.listdir(d))
    except OSError:
        return []
    return [os.path.join(folder, e) for e in entries
            if e.endswith(".xml") and not e.startswith(".")
            and os.path.isfile(os.path.join(d, e))]


def _signature(root):
    sig = []
    for rel in ["database.xml"] + [f for d in ("materials", "models", "environments")
                                   for f in _item_files(root, d)]:
        try:
            st = os.stat(os.path.join(root, rel))
            sig.append((rel, st.st_size, st.st_mtime_ns, st.st_ino))
        except OSError:
            pass
    return tuple(sig)


def read_db(path):
    """Read a database folder into a RefDB (no caching)."""
    db = RefDB(path)
    if not path or not os.path.isdir(path):
        return db
    db.exists = os.path.isfile(os.path.join(path, "database.xml"))
    if db.exists:
        try:
            root = parse_xml_file(os.path.join(path, "database.xml"))
            db.name = root.get("name")
            for el in root:
                if el.tag == "class":
                    try:
                        db.classes[el.get("name")] = int(el.get("id"))
                        db.class_effects[el.get("name")] = el.get("effects")
                    except (TypeError, ValueError):
                        db.errors.append("database.xml: bad class id")
                elif el.tag == "meta":
                    db.meta.append((el.get("key", ""), el.get("value", "")))
        except (OSError, XMLRefused) as exc:
            db.errors.append(str(exc))
    for rel in _item_files(path, "materials"):
        try:
            el = parse_xml_file(os.path.join(path, rel))
        except (OSError, XMLRefused) as exc:
            db.errors.append(str(exc))
            continue
        if el.tag != "material":
            continue
        refs = [t.get("file") for t in el.iter() if t.tag in ("texture", "image")
                and t.get("file")]
        fx = el.find("effects")
        db.materials.append(dict(id=el.get("id", ""), name=el.get("name"),
                                 kind=el.get("kind", "fixed"), tags=tokens(el.get("tags")),
                                 targets=tokens(el.get("targets")), pool=el.get("pool"),
                                 effects=fx.get("accept", "") if fx is not None else None,
                                 file=rel, refs=refs))
    for rel in _item_files(path, "models"):
        try:
            el = parse_xml_file(os.path.join(path, rel))
        except (OSError, XMLRefused) as exc:
            db.errors.append(str(exc))
            continue
        if el.tag != "model":
            continue
        slots = []
        for s in el.iter("slot"):
            for k in ("tags", "target", "material"):
                if s.get(k) is not None:
                    slots.append((s.get("name", ""), k, s.get(k)))
                    break
        refs = [m.get("file") for m in el.iter("mesh") if m.get("file")]
        db.models.append(dict(id=el.get("id", ""), name=el.get("name"), cls=el.get("class", ""),
                              tags=tokens(el.get("tags")), pool=el.get("pool"), slots=slots,
                              file=rel, refs=refs))
    for rel in _item_files(path, "environments"):
        try:
            el = parse_xml_file(os.path.join(path, rel))
        except (OSError, XMLRefused) as exc:
            db.errors.append(str(exc))
            continue
        if el.tag != "environment":
            continue
        db.environments.append(dict(id=el.get("id", ""), tags=tokens(el.get("tags")),
                                    pool=el.get("pool"), file=rel,
                                    refs=[el.get("file")] if el.get("file") else []))
    return db


_cache = {}


def reference_db(path):
    """read_db(path), cached by the files' sizes and times (re-checked once a second)."""
    if not path:
        return RefDB(path)
    path = os.path.abspath(path)
    now = time.monotonic()
    hit = _cache.get(path)
    if hit is not None and now - hit[0] < 1.0:
        return hit[2]
    sig = _signature(path) if os.path.isdir(path) else ()
    if hit is not None and hit[1] == sig:
        _cache[path] = (now, sig, hit[2])
        return hit[2]
    db = read_db(path)
    _cache[path] = (now, sig, db)
    return db


def scene_db_path(scene):
    p = scene.synthpipe.db_path
    return bpy.path.abspath(p) if p else ""
