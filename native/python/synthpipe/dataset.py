# SPDX-License-Identifier: GPL-3.0-or-later
"""Reading a synthpipe dataset (docs/training.md, "Reading a dataset").

Two layouts are accepted, found by what the folder holds:

- the output folder of ``synthpipe render`` (docs/format-outputs.md): the
  per-frame ``scene_NNNNNNNN.json`` files beside their pictures, passes and
  id maps, and ``coco_instances.json``;
- a dataset of ``synthpipe run`` (docs/format-dataset.md), and generally any
  folder tree holding such frames (one folder per split or shard): every
  per-frame JSON below the folder is a frame.

A per-frame JSON is recognised by its content (``"format"``, ``"image"`` and
``"objects"``), not by its name.  Frames come sorted by (split, variant,
index, file name), so the order does not depend on the file system.

Pixels are read with OpenImageIO's Python binding (Debian
python3-openimageio), imported only when pixels are asked for.
"""

import json
import os

__all__ = ["DatasetError", "Dataset", "Frame", "open_dataset"]

# The file names of the whole-batch files that are never frames.
_NOT_FRAMES = {"coco_instances.json"}


class DatasetError(Exception):
    """A folder that is not a dataset, or a frame whose files are missing:
    the message names the file."""


class Frame:
    """One frame: its per-frame JSON (``meta``) and the paths of its files."""

    def __init__(self, json_path, meta):
        self.json_path = json_path
        self.dir = os.path.dirname(json_path)
        self.meta = meta
        image = meta.get("image", {})
        self.width = int(image.get("width", 0))
        self.height = int(image.get("height", 0))
        self.image_path = os.path.join(self.dir, image["file"]) if image.get("file") else None
        stem = os.path.splitext(image.get("file") or os.path.basename(json_path))[0]
        self.name = stem
        self.exr_path = os.path.join(self.dir, image["exr"]) if image.get("exr") else None
        self.labels_exr_path = (os.path.join(self.dir, image["labels_exr"])
                                if image.get("labels_exr") else None)
        self.instance_path = os.path.join(self.dir, stem + "_instance.png")
        self.class_path = os.path.join(self.dir, stem + "_class.png")
        self.split = meta.get("split")
        self.variant = meta.get("variant")
        self.index = int(meta.get("index", 0))
        self.objects = list(meta.get("objects", []))

    @property
    def visible_objects(self):
        """The objects with at least one pixel in the picture."""
        return [o for o in self.objects if o.get("pixels", 0) > 0]

    @property
    def parameters(self):
        """``{name: {coord, u, value}}`` of the scene (docs/format-outputs.md)."""
        return self.meta.get("parameters", {})

    @property
    def vector(self):
        return self.meta.get("vector", [])

    def scene_path(self):
        """The scene description of the frame when it can be found: the
        path the JSON records (as written, or relative to the frame's
        folder), else ``NAME.xml`` beside the JSON; None otherwise."""
        cands = []
        rec = self.meta.get("scene")
        if rec:
            cands += [rec, os.path.join(self.dir, rec),
                      os.path.join(self.dir, os.path.basename(rec))]
        cands.append(os.path.join(self.dir, self.name + ".xml"))
        for c in cands:
            if os.path.isfile(c):
                return c
        return None

    # --- pixels ---------------------------------------------------------
    def read_image(self):
        """The picture as uint8, height x width x 3 (RGB)."""
        import numpy as np
        a = _read(self.image_path, "UINT8")
        if a.shape[2] == 1:
            a = np.repeat(a, 3, axis=2)
        return np.ascontiguousarray(a[:, :, :3])

    def read_instance(self):
        """The instance ids (uint16, height x width; 0 background)."""
        return _read(self.instance_path, "UINT16")[:, :, 0]

    def read_depth(self):
        """The depth pass in metres (float32, height x width; +inf on the
        background), of the picture as written: from ``_post.exr`` when an
        effect moved pixels, else from the main EXR."""
        path = self.labels_exr_path or self.exr_path
        if not path:
            raise DatasetError("%s: the frame has no EXR" % self.json_path)
        return _read_channel(path, "ViewLayer.Depth.Z")

    def read_exr_header(self, name):
        """An attribute of the main EXR's header (None when absent)."""
        import OpenImageIO as oiio
        inp = oiio.ImageInput.open(self.exr_path)
        if not inp:
            raise DatasetError("%s: %s" % (self.exr_path, oiio.geterror()))
        try:
            return inp.spec().getattribute(name)
        finally:
            inp.close()


class Dataset:
    """Every frame below a folder, with the categories and provenance."""

    def __init__(self, root, frames, categories, kind, info):
        self.root = root
        self.frames = frames
        self.categories = categories      # {class id: name}
        self.kind = kind                  # "render" or "run"
        self.info = info                  # what the dataset says of itself

    def __len__(self):
        return len(self.frames)

    def __getitem__(self, i):
        return self.frames[i]

    @property
    def splits(self):
        return sorted({f.split for f in self.frames if f.split is not None})

    def subset(self, split=None, variant=None):
        """The frames of one split (and variant), as a Dataset."""
        fr = [f for f in self.frames
              if (split is None or f.split == split) and (variant is None or f.variant == variant)]
        return Dataset(self.root, fr, self.categories, self.kind, self.info)


def _frame_meta(path):
    try:
        with open(path, encoding="utf-8") as fh:
            meta = json.load(fh)
    except (OSError, ValueError) as e:
        raise DatasetError("%s: %s" % (path, e)) from None
    if isinstance(meta, dict) and "format" in meta and "image" in meta and "objects" in meta:
        return meta
    return None


def _run_manifest(root):
    """What a ``synthpipe run`` dataset says of itself (docs/format-dataset.md):
    the dataset manifest's fields, or {} for a plain render folder."""
    for name in ("dataset.json", "manifest.json"):
        p = os.path.join(root, name)
        if os.path.isfile(p):
            try:
                with open(p, encoding="utf-8") as fh:
                    d = json.load(fh)
            except (OSError, ValueError) as e:
                raise DatasetError("%s: %s" % (p, e)) from None
            if isinstance(d, dict):
                d["_file"] = p
                return d
    return {}


def open_dataset(path):
    """Read the dataset at ``path`` (either layout; module docstring)."""
    if not os.path.isdir(path):
        raise DatasetError("%s: not a folder" % path)
    root = os.path.abspath(path)
    info = _run_manifest(root)
    frames, categories = [], {}
    for d, subdirs, files in os.walk(root):
        subdirs.sort()
        for name in sorted(files):
            p = os.path.join(d, name)
            if name == "coco_instances.json" or (name.startswith("coco") and name.endswith(".json")):
                try:
                    with open(p, encoding="utf-8") as fh:
                        coco = json.load(fh)
                    for c in coco.get("categories", []):
                        categories[int(c["id"])] = c["name"]
                except (OSError, ValueError, KeyError, TypeError, AttributeError):
                    raise DatasetError("%s: not a COCO instances file" % p) from None
                continue
            if not name.endswith(".json") or name in _NOT_FRAMES or ".tmp-" in name:
                continue
            meta = _frame_meta(p)
            if meta is not None:
                frames.append(Frame(p, meta))
    if not frames:
        raise DatasetError("%s: no frames (no per-frame JSON of synthpipe render or run "
                           "below this folder)" % path)
    for f in frames:
        for o in f.objects:
            if "class_id" in o and int(o["class_id"]) not in categories:
                categories[int(o["class_id"])] = o.get("class", str(o["class_id"]))
    frames.sort(key=lambda f: (f.split or "", f.variant or "", f.index, f.json_path))
    kind = "run" if info else "render"
    return Dataset(root, frames, dict(sorted(categories.items())), kind, info)


# --- OpenImageIO -------------------------------------------------------------

def _read(path, fmt):
    import OpenImageIO as oiio
    if not path:
        raise DatasetError("no file")
    inp = oiio.ImageInput.open(path)
    if not inp:
        raise DatasetError("%s: %s" % (path, oiio.geterror()))
    try:
        a = inp.read_image(getattr(oiio, fmt))
    finally:
        inp.close()
    if a is None:
        raise DatasetError("%s: cannot be read" % path)
    if a.ndim == 2:
        a = a[:, :, None]
    return a


def _read_channel(path, channel):
    import OpenImageIO as oiio
    inp = oiio.ImageInput.open(path)
    if not inp:
        raise DatasetError("%s: %s" % (path, oiio.geterror()))
    try:
        names = list(inp.spec().channelnames)
        if channel not in names:
            raise DatasetError("%s: no channel %s" % (path, channel))
        i = names.index(channel)
        a = inp.read_image(0, 0, i, i + 1, oiio.FLOAT)
    finally:
        inp.close()
    return a[:, :, 0]
