# SPDX-License-Identifier: GPL-3.0-or-later
"""Reading a synthpipe dataset (docs/training.md, "Reading a dataset").

Two layouts are accepted, found by what the folder holds:

- the output folder of ``synthpipe render`` (docs/format-outputs.md): the
  per-frame ``scene_NNNNNNNN.json`` files beside their pictures, passes and
  id maps, and ``coco_instances.json``;
- a dataset of ``synthpipe run`` (docs/format-dataset.md), recognised by its
  manifest ``dataset.json``: its done frames in frame-id order (paths from
  the manifest, kept inside the folder), its failed frames in ``failed``.

Without a manifest, every per-frame JSON below the folder is a frame (so a
tree of render folders, one per split, reads as one dataset): a per-frame
JSON is recognised by its content (``"format"``, ``"image"`` and
``"objects"``), not by its name, and frames come sorted by (split, variant,
index, file name), so the order does not depend on the file system.

Pixels are read with OpenImageIO's Python binding (Debian
python3-openimageio), imported only when pixels are asked for.
"""

import json
import os

__all__ = ["DatasetError", "Dataset", "Frame", "open_dataset"]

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
        self.id = None                    # a run dataset's frame id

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
        self.info = info                  # a run dataset's manifest, else {}
        self.failed = []                  # a run dataset's failed frame entries

    def __len__(self):
        return len(self.frames)

    def __getitem__(self, i):
        return self.frames[i]

    @property
    def splits(self):
        return sorted({f.split for f in self.frames if f.split is not None})

    def subset(self, split=None, variant=None):
        """The frames of one split (and variant), as a Dataset.  None: every
        split (every variant); variant "": the base scenario's frames only."""
        fr = [f for f in self.frames
              if (split is None or f.split == split) and
              (variant is None or f.variant == (variant or None))]
        ds = Dataset(self.root, fr, self.categories, self.kind, self.info)
        ds.failed = self.failed
        return ds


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
    """The manifest ``dataset.json`` of a ``synthpipe run`` dataset
    (docs/format-dataset.md), or {} for a plain render folder."""
    p = os.path.join(root, "dataset.json")
    if not os.path.isfile(p):
        return {}
    try:
        with open(p, encoding="utf-8") as fh:
            d = json.load(fh)
    except (OSError, ValueError) as e:
        raise DatasetError("%s: %s" % (p, e)) from None
    if not isinstance(d, dict) or "frames" not in d or not isinstance(d["frames"], list):
        raise DatasetError("%s: not a synthpipe dataset manifest (no frames list)" % p)
    return d


def _inside(root, rel, manifest):
    """root/rel, refused when rel leaves the folder."""
    p = os.path.normpath(os.path.join(root, rel))
    if os.path.isabs(rel) or not (p + os.sep).startswith(root + os.sep):
        raise DatasetError("%s: path '%s' leaves the dataset folder" % (manifest, rel))
    return p


def _read_categories(p, categories):
    try:
        with open(p, encoding="utf-8") as fh:
            coco = json.load(fh)
        for c in coco.get("categories", []):
            categories[int(c["id"])] = c["name"]
    except (OSError, ValueError, KeyError, TypeError, AttributeError):
        raise DatasetError("%s: not a COCO instances file" % p) from None


def _frames_of_manifest(root, info):
    """The done frames the manifest lists (in id order) and the failed ones."""
    mp = os.path.join(root, "dataset.json")
    frames, failed = [], []
    for e in info["frames"]:
        if not isinstance(e, dict):
            raise DatasetError("%s: a frame entry is not an object" % mp)
        if e.get("status") != "done":
            failed.append(e)
            continue
        try:
            rel = e["files"]["meta"]["path"]
        except (KeyError, TypeError):
            raise DatasetError("%s: frame %s has no meta file" % (mp, e.get("id"))) from None
        p = _inside(root, rel, mp)
        meta = _frame_meta(p)
        if meta is None:
            raise DatasetError("%s: not a per-frame JSON (frame %s of %s)" % (p, e.get("id"), mp))
        f = Frame(p, meta)
        f.id = e.get("id")
        # a run names the split `all` when the scenario has none
        if f.split is None:
            f.split = e.get("split")
        if f.variant is None:
            f.variant = e.get("variant")
        frames.append(f)
    return frames, failed


def open_dataset(path):
    """Read the dataset at ``path`` (either layout; module docstring)."""
    if not os.path.isdir(path):
        raise DatasetError("%s: not a folder" % path)
    root = os.path.abspath(path)
    info = _run_manifest(root)
    frames, categories, failed = [], {}, []
    if info:
        frames, failed = _frames_of_manifest(root, info)
        for g in info.get("groups", []):
            coco = g.get("coco") if isinstance(g, dict) else None
            if coco and os.path.isfile(_inside(root, coco, "dataset.json")):
                _read_categories(_inside(root, coco, "dataset.json"), categories)
    else:
        for d, subdirs, files in os.walk(root):
            subdirs.sort()
            for name in sorted(files):
                p = os.path.join(d, name)
                if name == "coco_instances.json":
                    _read_categories(p, categories)
                    continue
                if not name.endswith(".json") or ".tmp-" in name or name.endswith("_coco.json"):
                    continue
                meta = _frame_meta(p)
                if meta is not None:
                    frames.append(Frame(p, meta))
        frames.sort(key=lambda f: (f.split or "", f.variant or "", f.index, f.json_path))
    if not frames:
        raise DatasetError("%s: no frames (no per-frame JSON of synthpipe render or run "
                           "below this folder)" % path)
    for f in frames:
        for o in f.objects:
            if "class_id" in o and int(o["class_id"]) not in categories:
                categories[int(o["class_id"])] = o.get("class", str(o["class_id"]))
    kind = "run" if info else "render"
    ds = Dataset(root, frames, dict(sorted(categories.items())), kind, info)
    ds.failed = failed
    return ds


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
        spec = inp.spec()
        a = inp.read_image(0, 0, i, i + 1, oiio.FLOAT)
    finally:
        inp.close()
    # an overscanned render (docs/post.md#overscan): the picture is the
    # display window inside the data window
    x, y = spec.full_x - spec.x, spec.full_y - spec.y
    return a[y:y + spec.full_height, x:x + spec.full_width, 0]
