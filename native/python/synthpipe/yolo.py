# SPDX-License-Identifier: GPL-3.0-or-later
"""``synthpipe yolo DATASET``: YOLO text labels of a dataset (docs/training.md).

    python3 -m synthpipe.yolo DATASET [--out DIR] [--images link|copy|none] [--quiet]

Writes, per split (a folder named after it; ``SPLIT-VARIANT`` for a variant;
everything in ``OUT/`` itself when the dataset has no splits):

    OUT/[SPLIT/]images/NAME.png     the picture (a hard link, else a copy)
    OUT/[SPLIT/]labels/NAME.txt     one line per visible object:
                                    CLASS XC YC W H
    OUT/data.yaml                   path, the splits' image folders, names

``CLASS`` is the 0-based position of the object's class among the dataset's
categories sorted by class id (``names`` in data.yaml maps it back to the
name); ``XC YC W H`` the box centre and size divided by the image width and
height (the box is the per-frame JSON's ``bbox`` of the visible pixels, pixel
edges: ``XC = (x + w / 2) / width``), six decimals.  A frame without visible
objects gets an empty label file (a background image).  This is the layout
Ultralytics' YOLO reads (``images/`` beside ``labels/``).  Every file is
written to a temporary name and renamed.
"""

import argparse
import os
import shutil
import sys

from synthpipe.dataset import DatasetError, open_dataset

__all__ = ["label_lines", "write", "main"]


def class_index(categories):
    """{class id: 0-based YOLO class} for the categories sorted by id."""
    return {cid: i for i, cid in enumerate(sorted(categories))}


def label_lines(frame, index):
    """The YOLO label lines of one frame."""
    W, H = float(frame.width), float(frame.height)
    out = []
    for o in frame.visible_objects:
        x, y, w, h = (float(v) for v in o["bbox"])
        out.append("%d %.6f %.6f %.6f %.6f" % (index[int(o["class_id"])], (x + w / 2) / W,
                                               (y + h / 2) / H, w / W, h / H))
    return out


def _group(frame):
    if frame.split is None and frame.variant is None:
        return ""
    name = frame.split or "all"
    return name + ("-" + frame.variant if frame.variant else "")


def _write_text(path, text):
    tmp = "%s.tmp-%d" % (path, os.getpid())
    with open(tmp, "w", encoding="utf-8") as fh:
        fh.write(text)
    os.replace(tmp, path)


def _place_image(src, dst, how):
    tmp = "%s.tmp-%d" % (dst, os.getpid())
    if how == "link":
        try:
            os.link(src, tmp)
        except OSError:
            shutil.copyfile(src, tmp)
    else:
        shutil.copyfile(src, tmp)
    os.replace(tmp, dst)


def write(dataset, out, images="link"):
    """Write the labels (and images) of a Dataset into out; returns
    {group: frames}."""
    index = class_index(dataset.categories)
    groups = {}
    for f in dataset.frames:
        g = _group(f)
        base = os.path.join(out, g) if g else out
        os.makedirs(os.path.join(base, "labels"), exist_ok=True)
        lines = label_lines(f, index)
        _write_text(os.path.join(base, "labels", f.name + ".txt"),
                    "".join(line + "\n" for line in lines))
        if images != "none":
            os.makedirs(os.path.join(base, "images"), exist_ok=True)
            _place_image(f.image_path,
                         os.path.join(base, "images", os.path.basename(f.image_path)), images)
        groups[g] = groups.get(g, 0) + 1
    names = sorted(index, key=index.get)
    yaml = ["# YOLO dataset written by `synthpipe yolo` (docs/training.md)",
            "path: %s" % os.path.abspath(out)]
    keys = sorted(groups)
    folder = (lambda g: (g + "/images") if g else "images")
    train = next((g for g in keys if g.split("-")[0] == "train"), keys[0])
    val = next((g for g in keys if g.split("-")[0] in ("val", "validation")), train)
    yaml.append("train: %s" % folder(train))
    yaml.append("val: %s" % folder(val))
    test = next((g for g in keys if g.split("-")[0] == "test"), None)
    if test is not None:
        yaml.append("test: %s" % folder(test))
    for g in keys:
        if g not in (train, val, test):
            yaml.append("# %s: %s (%d frames)" % (g, folder(g), groups[g]))
    yaml.append("nc: %d" % len(names))
    yaml.append("names:")
    for i, cid in enumerate(names):
        yaml.append("  %d: %s" % (i, dataset.categories[cid]))
    _write_text(os.path.join(out, "data.yaml"), "\n".join(yaml) + "\n")
    return groups


def main(argv=None):
    ap = argparse.ArgumentParser(prog="synthpipe yolo", allow_abbrev=False,
                                 description="Write YOLO text labels of a synthpipe dataset "
                                             "(docs/training.md).")
    ap.add_argument("dataset", metavar="DATASET",
                    help="a `synthpipe run` dataset or a `synthpipe render` output folder")
    ap.add_argument("--out", metavar="DIR", help="output folder (default DATASET/yolo)")
    ap.add_argument("--images", choices=("link", "copy", "none"), default="link",
                    help="the pictures beside the labels: hard links (default; a copy across "
                         "file systems), copies, or none")
    ap.add_argument("--quiet", action="store_true", help="print nothing but errors")
    a = ap.parse_args(argv)
    try:
        ds = open_dataset(a.dataset)
        out = a.out or os.path.join(a.dataset, "yolo")
        groups = write(ds, out, a.images)
    except DatasetError as e:
        print("synthpipe yolo: %s" % e, file=sys.stderr)
        return 2
    except OSError as e:
        print("synthpipe yolo: %s: %s" % (e.filename or "", e.strerror or e), file=sys.stderr)
        return 1
    if not a.quiet:
        print("yolo: %s (%s)" % (out, ", ".join("%s: %d frames" % (g or "all", n)
                                                for g, n in sorted(groups.items()))))
    return 0


if __name__ == "__main__":
    sys.exit(main())
