# SPDX-License-Identifier: GPL-3.0-or-later
"""``synthpipe report DATASET``: a self-contained HTML page of what a dataset
contains (docs/report.md).

    python3 -m synthpipe.report DATASET [--out FILE.html] [--scenario FILE --db DIR]
                                [--tiles N] [--quiet]

The page holds every picture as a data URI (PNG) and needs no network: a
contact sheet with the boxes drawn, histograms of classes and materials, the
distributions of box sizes and occlusion, for every scenario parameter the
histogram of its values against the distribution the scenario asks for,
and scatter plots of pairs of sample coordinates (the Sobol stratification).
Plots are drawn with matplotlib (Agg).

The scenario's distributions come from the C library through the native
module: ``Sampler.param_map(name, us)`` (``sp_sampler_param_map``) maps
``M`` evenly spaced coordinates ``u = (k + 0.5) / M`` through the split's and
variant's effective distribution; the histogram of those values is the
distribution's mass per bin to within 1/M per bin edge.  No distribution is
re-implemented here.  Without ``--scenario``/``--db`` (a ``run`` dataset records
the scenario's file name and hash, not its folder) or without the module,
the values are shown alone and the page says why; a scenario whose SHA-256
differs from the one a run dataset records is drawn all the same, with a
warning on the page.

Exit status: 0 written, 2 bad input (not a dataset, missing scenario), 1 an
I/O error.  The page is written to ``FILE.tmp-PID`` and renamed.
"""

import argparse
import base64
import html
import io
import math
import os
import re
import sys
import xml.etree.ElementTree as ET

from synthpipe import load_native
from synthpipe.dataset import DatasetError, open_dataset

# Coordinates evaluated per parameter for its expected distribution.
EXPECTED_POINTS = 8192
# The occlusion fields of an object (issue 14, the `amodal` work): any
# numeric object field whose name matches is plotted.
OCCLUSION_FIELD = re.compile(r"occlu|visib|trunc", re.I)


class ReportError(Exception):
    pass


# --- helpers -------------------------------------------------------------------

def _slug(name):
    return re.sub(r"[^A-Za-z0-9]+", "-", name).strip("-") or "param"


def _png(fig):
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=100, metadata={"Software": None})
    import matplotlib.pyplot as plt
    plt.close(fig)
    return "data:image/png;base64," + base64.b64encode(buf.getvalue()).decode("ascii")


def _img(elem_id, uri, alt):
    return '<img id="%s" src="%s" alt="%s">' % (elem_id, uri, html.escape(alt, quote=True))


def _section(elem_id, title, body, note=None):
    out = ['<section id="%s"><h2>%s</h2>' % (elem_id, html.escape(title))]
    if note:
        out.append('<p class="note">%s</p>' % note)
    out.append(body)
    out.append("</section>")
    return "\n".join(out)


# --- what the report needs from the dataset ------------------------------------

def _materials(frames):
    """Per-slot material counts from the scene descriptions, else per-scene
    presence from the EXRs' Cryptomatte manifests.  (counts, how)"""
    counts, from_xml, from_exr = {}, 0, 0
    for f in frames:
        sp = f.scene_path()
        mats = None
        if sp:
            try:
                root = ET.parse(sp).getroot()
                mats = [s.get("material") for s in root.iter("slot") if s.get("material")]
                from_xml += 1
            except (ET.ParseError, OSError):
                mats = None
        if mats is None and f.exr_path and os.path.isfile(f.exr_path):
            man = f.read_exr_header("cryptomatte/c7dbf5e/manifest")
            if man:
                import json
                mats = sorted(json.loads(man))
                from_exr += 1
        for m in mats or []:
            counts[m] = counts.get(m, 0) + 1
    if from_xml and not from_exr:
        how = "material slots of the scene descriptions (%d scenes)" % from_xml
    elif from_exr and not from_xml:
        how = ("scenes using each material (the EXRs' CryptoMaterial manifests; the scene "
               "descriptions were not found)")
    elif from_exr:
        how = "slots of %d scene descriptions and materials of %d EXR manifests" % (from_xml, from_exr)
    else:
        how = None
    return counts, how


def _samplers(frames, scenario, db, native):
    """{(split, variant): Sampler} for the groups of frames, and a note on
    what could not be had."""
    if native is None:
        return {}, ("the native module _synthpipe is not available (build with "
                    "SP_BUILD_PYTHON=ON): values shown without the scenario's distribution")
    if not scenario or not db:
        return {}, ("no scenario and database given (--scenario FILE --db DIR): values shown "
                    "without the scenario's distribution")
    try:
        sc = native.Scenario(scenario)
        dbase = native.Database(db)
    except native.Error as e:
        raise ReportError(str(e)) from None
    out = {}
    for key in sorted({(f.split, f.variant) for f in frames}, key=lambda k: (k[0] or "", k[1] or "")):
        split = key[0]
        if split is not None and split not in sc.splits:
            if split == "all" and not sc.splits:
                split = None          # a run names the one implicit split `all`
            else:
                raise ReportError("%s: the dataset's split '%s' is not in the scenario"
                                  % (scenario, split))
        if key[1] is not None and key[1] not in sc.variants:
            raise ReportError("%s: the dataset's variant '%s' is not in the scenario"
                              % (scenario, key[1]))
        try:
            out[key] = native.Sampler(sc, dbase, split=split, variant=key[1])
        except native.Error as e:
            raise ReportError(str(e)) from None
    # keep the objects alive with the samplers
    out["_keep"] = (sc, dbase)
    return out, None


def _expected(samplers, groups, name):
    """Expected values of parameter `name`: a list of (weight, values) per
    group, the values param_map gives at evenly spaced u; None when the
    parameter has no distribution of its own or no sampler is there."""
    if not samplers:
        return None
    us = [(k + 0.5) / EXPECTED_POINTS for k in range(EXPECTED_POINTS)]
    parts = []
    for key, n in groups.items():
        s = samplers.get(key)
        if s is None:
            return None
        try:
            parts.append((n, s.param_map(name, us)))
        except (KeyError, ValueError):
            return None
    return parts


# --- plots ---------------------------------------------------------------------

def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    plt.rcParams.update({"font.size": 9, "axes.titlesize": 10, "figure.dpi": 100})
    return plt


def _class_colors(categories):
    plt = _plt()
    cmap = plt.get_cmap("tab20")
    return {cid: cmap(i % 20) for i, cid in enumerate(sorted(categories))}


def contact_sheet(frames, categories, tiles):
    plt = _plt()
    from matplotlib.patches import Rectangle
    n = min(tiles, len(frames))
    picks = sorted({round(i * (len(frames) - 1) / max(n - 1, 1)) for i in range(n)})
    chosen = [frames[i] for i in picks]
    cols = min(6, len(chosen))
    rows = math.ceil(len(chosen) / cols)
    w = max(f.width for f in chosen) or 320
    h = max(f.height for f in chosen) or 240
    tile_w = 3.0
    fig, axes = plt.subplots(rows, cols, figsize=(cols * tile_w, rows * tile_w * h / w + rows * 0.3),
                             squeeze=False)
    colors = _class_colors(categories)
    for ax in axes.flat:
        ax.axis("off")
    for ax, f in zip(axes.flat, chosen):
        ax.imshow(f.read_image(), interpolation="nearest")
        for o in f.visible_objects:
            x, y, bw, bh = o["bbox"]
            c = colors.get(int(o.get("class_id", 0)), "yellow")
            ax.add_patch(Rectangle((x - 0.5, y - 0.5), bw, bh, fill=False, edgecolor=c, linewidth=1.2))
            ax.text(x - 0.5, y - 1.5, o.get("class", ""), color="white", fontsize=6,
                    bbox={"facecolor": c, "edgecolor": "none", "pad": 0.8})
        label = "%s #%d" % (f.split, f.index) if f.split else "#%d" % f.index
        ax.set_title(label, fontsize=7)
    fig.tight_layout(pad=0.3)
    return _png(fig), len(chosen)


def bar_chart(labels, values, title, xlabel, expected=None, horizontal=False):
    plt = _plt()
    import numpy as np
    n = len(labels)
    if horizontal:
        fig, ax = plt.subplots(figsize=(7, max(2.0, 0.22 * n + 0.8)))
        ypos = np.arange(n)
        ax.barh(ypos, values, color="#4c72b0", label="dataset")
        if expected is not None:
            ax.scatter(expected, ypos, color="#dd5555", marker="|", s=120, zorder=3, label="scenario")
            ax.legend(loc="lower right")
        ax.set_yticks(ypos)
        ax.set_yticklabels(labels)
        ax.invert_yaxis()
        ax.set_xlabel(xlabel)
    else:
        fig, ax = plt.subplots(figsize=(7, 3.2))
        xpos = np.arange(n)
        ax.bar(xpos, values, color="#4c72b0", label="dataset")
        if expected is not None:
            ax.scatter(xpos, expected, color="#dd5555", marker="_", s=300, zorder=3, linewidths=2.5,
                       label="scenario")
            ax.legend()
        ax.set_xticks(xpos)
        ax.set_xticklabels(labels, rotation=40, ha="right")
        ax.set_ylabel(xlabel)
    ax.set_title(title)
    fig.tight_layout()
    return _png(fig)


def box_plots(frames):
    plt = _plt()
    import numpy as np
    ws, hs, fill = [], [], []
    for f in frames:
        for o in f.visible_objects:
            x, y, bw, bh = o["bbox"]
            ws.append(bw)
            hs.append(bh)
            fill.append(o["pixels"] / float(bw * bh) if bw * bh else 0.0)
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.3))
    size = np.sqrt(np.asarray(ws, float) * np.asarray(hs, float))
    if len(size):
        bins = np.geomspace(max(1.0, size.min()), max(2.0, size.max()) * 1.001, 25)
        axes[0].hist(size, bins=bins, color="#4c72b0")
        axes[0].set_xscale("log")
    axes[0].set_xlabel("box size sqrt(w h) [px]")
    axes[0].set_ylabel("boxes")
    axes[0].set_title("Box size")
    axes[1].scatter(ws, hs, s=8, alpha=0.6, color="#4c72b0")
    axes[1].set_xlabel("width [px]")
    axes[1].set_ylabel("height [px]")
    axes[1].set_title("Box width and height")
    axes[2].hist(fill, bins=np.linspace(0, 1, 21), color="#4c72b0")
    axes[2].set_xlabel("visible pixels / box area")
    axes[2].set_title("Box fill")
    fig.tight_layout()
    return _png(fig), len(ws)


def occlusion_plots(frames):
    """Histograms of the objects' occlusion fields, or None when the dataset
    has none."""
    fields = {}
    for f in frames:
        for o in f.objects:
            for k, v in o.items():
                if OCCLUSION_FIELD.search(k) and isinstance(v, (int, float)) and not isinstance(v, bool):
                    fields.setdefault(k, []).append(float(v))
    if not fields:
        return None, []
    plt = _plt()
    names = sorted(fields)
    fig, axes = plt.subplots(1, len(names), figsize=(4 * len(names), 3.2), squeeze=False)
    for ax, k in zip(axes.flat, names):
        v = fields[k]
        lo, hi = min(v), max(v)
        if 0.0 <= lo and hi <= 1.0:
            lo, hi = 0.0, 1.0
        ax.hist(v, bins=20, range=(lo, hi if hi > lo else lo + 1), color="#4c72b0")
        ax.set_xlabel(k)
        ax.set_ylabel("objects")
        ax.set_title(k)
    fig.tight_layout()
    return _png(fig), names


def param_plot(name, observed, expected, nframes):
    """The histogram of one parameter's values against the scenario's
    distribution.  observed: values of the frames (float or str); expected:
    [(weight, values)] or None."""
    plt = _plt()
    import numpy as np
    numeric = all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in observed)
    if expected is not None:
        numeric = numeric and all(isinstance(v, float) for _, vals in expected for v in vals)
    total = float(sum(n for n, _ in expected)) if expected else 0.0
    fig, ax = plt.subplots(figsize=(5.2, 3.0))
    if numeric:
        obs = np.asarray(observed, float)
        allv = obs if expected is None else np.concatenate([obs] + [np.asarray(v) for _, v in expected])
        lo, hi = float(allv.min()), float(allv.max())
        if hi - lo <= 1e-12 * max(1.0, abs(hi)):
            # a fixed value
            ax.bar([0], [len(obs)], color="#4c72b0", label="dataset")
            if expected is not None:
                ax.scatter([0], [nframes], color="#dd5555", marker="_", s=400, linewidths=2.5,
                           zorder=3, label="scenario")
            ax.set_xticks([0])
            ax.set_xticklabels(["%g" % lo])
        else:
            nb = int(min(30, max(8, 2 * math.sqrt(len(obs)))))
            edges = np.linspace(lo, hi, nb + 1)
            ax.hist(obs, bins=edges, color="#4c72b0", label="dataset (%d)" % len(obs))
            if expected is not None:
                mass = np.zeros(nb)
                for n, vals in expected:
                    h, _ = np.histogram(np.asarray(vals), bins=edges)
                    mass += n / total * h / len(vals)
                ax.stairs(mass * len(obs), edges, color="#dd5555", linewidth=2, label="scenario")
        ax.set_xlabel(name)
    else:
        cats = sorted({str(v) for v in observed} |
                      ({str(v) for _, vals in expected for v in vals} if expected else set()))
        xpos = np.arange(len(cats))
        counts = [sum(1 for v in observed if str(v) == c) for c in cats]
        ax.bar(xpos, counts, color="#4c72b0", label="dataset (%d)" % len(observed))
        if expected is not None:
            exp = []
            for c in cats:
                exp.append(sum(n / total * sum(1 for v in vals if str(v) == c) / len(vals)
                               for n, vals in expected) * len(observed))
            ax.scatter(xpos, exp, color="#dd5555", marker="_", s=250, linewidths=2.5, zorder=3,
                       label="scenario")
        ax.set_xticks(xpos)
        ax.set_xticklabels(cats, rotation=45, ha="right", fontsize=7)
    ax.set_ylabel("frames")
    ax.set_title(name)
    ax.legend(fontsize=7)
    fig.tight_layout()
    return _png(fig)


def coordinate_pairs(frames, names_of_coord):
    """Scatter plots of the coordinate pairs (k, k + 1) of the sample vectors,
    with the grid of the elementary intervals a Sobol sequence fills: for N
    points, squares of side 2^-m with 4^m <= N."""
    plt = _plt()
    import numpy as np
    vecs = [f.vector for f in frames if f.vector]
    if not vecs:
        return None, 0
    dims = min(len(v) for v in vecs)
    if dims < 2:
        return None, 0
    V = np.asarray([v[:dims] for v in vecs], float)
    splits = [f.split for f in frames if f.vector]
    pairs = [(k, k + 1) for k in range(dims - 1)]
    cols = min(5, len(pairs))
    rows = math.ceil(len(pairs) / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(cols * 2.6, rows * 2.75), squeeze=False)
    m = int(math.floor(math.log(max(len(V), 1), 4)))
    cmap = plt.get_cmap("tab10")
    split_names = sorted({s or "" for s in splits})
    for ax in axes.flat:
        ax.axis("off")
    for ax, (a, b) in zip(axes.flat, pairs):
        ax.axis("on")
        for t in np.linspace(0, 1, 2 ** m + 1):
            ax.axhline(t, color="#cccccc", linewidth=0.5)
            ax.axvline(t, color="#cccccc", linewidth=0.5)
        for si, sname in enumerate(split_names):
            sel = np.asarray([(s or "") == sname for s in splits])
            ax.scatter(V[sel, a], V[sel, b], s=6, color=cmap(si % 10), label=sname or None)
        ax.set_xlim(0, 1)
        ax.set_ylim(0, 1)
        ax.set_aspect("equal")
        ax.set_xticks([0, 1])
        ax.set_yticks([0, 1])
        ax.set_xlabel("u%d %s" % (a, names_of_coord.get(a, "")), fontsize=7)
        ax.set_ylabel("u%d %s" % (b, names_of_coord.get(b, "")), fontsize=7)
    if len(split_names) > 1:
        axes.flat[0].legend(fontsize=6, loc="upper right")
    fig.tight_layout()
    return _png(fig), len(pairs)


# --- the page ------------------------------------------------------------------

CSS = """
body { font-family: DejaVu Sans, Helvetica, Arial, sans-serif; margin: 1.5em; color: #222;
       background: #fff; max-width: 1400px; }
h1 { font-size: 1.5em; } h2 { font-size: 1.2em; border-bottom: 1px solid #ccc; }
table { border-collapse: collapse; } td, th { padding: 2px 10px; text-align: left;
       border-bottom: 1px solid #eee; }
.note { color: #555; font-size: 0.9em; } .missing { color: #a33; font-weight: bold; }
.params { display: flex; flex-wrap: wrap; gap: 8px; } img { max-width: 100%; }
"""


def build(dataset, scenario=None, db=None, tiles=24, native=None):
    """The report page (str) of a Dataset."""
    frames = dataset.frames
    if native is None:
        native = load_native()
    samplers, dist_note = _samplers(frames, scenario, db, native)
    groups = {}
    for f in frames:
        groups[(f.split, f.variant)] = groups.get((f.split, f.variant), 0) + 1

    parts = []
    # summary
    nobj = sum(len(f.visible_objects) for f in frames)
    sizes = sorted({"%dx%d" % (f.width, f.height) for f in frames})
    meta0 = frames[0].meta
    rows = [("dataset", dataset.root), ("layout", dataset.kind),
            ("scenario", meta0.get("scenario", "?") + (" (%s)" % scenario if scenario else "")),
            ("database", meta0.get("database", "?") + (" (%s)" % db if db else "")),
            ("frames", str(len(frames))),
            ("splits", ", ".join("%s: %d" % ((k[0] or "-") + ("+" + k[1] if k[1] else ""), n)
                                 for k, n in sorted(
                groups.items(), key=lambda kv: (kv[0][0] or "", kv[0][1] or "")))),
            ("sequence", "%s, seed %s" % (meta0.get("sequence", "?"), meta0.get("seed", "?"))),
            ("image size", ", ".join(sizes)),
            ("visible objects", str(nobj))]
    if dataset.kind == "run":
        rows.append(("frames total", str(dataset.info.get("frames_total", "?"))))
        rows.append(("failed frames", str(len(dataset.failed))))
        if "shard" in dataset.info:
            sh = dataset.info["shard"]
            rows.append(("shard", "%s/%s" % (sh.get("index"), sh.get("count"))))
        rows.append(("generator", str(dataset.info.get("generator", "?"))))
    table = "<table>" + "".join("<tr><th>%s</th><td>%s</td></tr>" % (html.escape(a), html.escape(b))
                                for a, b in rows) + "</table>"
    parts.append(_section("summary", "Summary", table))
    if dataset.failed:
        shown = dataset.failed[:50]
        rows = "".join("<tr><td>%s</td><td>%s</td><td><pre>%s</pre></td></tr>" % (
            html.escape(str(e.get("id", ""))), html.escape(str(e.get("stem", ""))),
            html.escape(str(e.get("error", "")))) for e in shown)
        parts.append(_section("failed", "Failed frames",
                              "<table><tr><th>id</th><th>frame</th><th>error</th></tr>%s</table>"
                              % rows, "%d failed frames%s." % (
                                  len(dataset.failed),
                                  ", the first 50 shown" if len(dataset.failed) > 50 else "")))

    uri, n = contact_sheet(frames, dataset.categories, tiles)
    parts.append(_section("contact", "Contact sheet",
                          _img("contact-sheet", uri, "contact sheet"),
                          "%d of %d frames, evenly spread; boxes of the visible objects "
                          "(per-frame JSON <code>bbox</code>), coloured by class." % (n, len(frames))))

    counts = {cid: 0 for cid in dataset.categories}
    for f in frames:
        for o in f.visible_objects:
            cid = int(o.get("class_id", 0))
            counts[cid] = counts.get(cid, 0) + 1
    labels = [dataset.categories.get(c, str(c)) for c in counts]
    parts.append(_section("classes", "Classes",
                          _img("hist-classes", bar_chart(labels, list(counts.values()),
                                                         "Visible objects per class", "objects"),
                               "class histogram"),
                          "Every class of the database; objects with at least one visible pixel."))

    mats, how = _materials(frames)
    if mats:
        order = sorted(mats, key=lambda k: (-mats[k], k))
        body = _img("hist-materials", bar_chart(order, [mats[k] for k in order], "Materials",
                                                "count", horizontal=True), "material histogram")
        parts.append(_section("materials", "Materials", body, html.escape("Counted: " + how + ".")))
    else:
        parts.append(_section("materials", "Materials",
                              '<p id="materials-missing" class="missing">not in this dataset</p>',
                              "Neither the scene descriptions nor EXRs with a CryptoMaterial "
                              "manifest were found."))

    uri, nbox = box_plots(frames)
    parts.append(_section("boxes", "Boxes", _img("box-sizes", uri, "box size distribution"),
                          "%d boxes of visible objects: size, shape, and how much of the box "
                          "the object's visible pixels fill." % nbox))

    uri, fields = occlusion_plots(frames)
    if uri:
        parts.append(_section("occlusion", "Occlusion", _img("occlusion-plots", uri, "occlusion"),
                              "Object fields: " + ", ".join(html.escape(f) for f in fields) + "."))
    else:
        parts.append(_section("occlusion", "Occlusion",
                              '<p id="occlusion-missing" class="missing">not in this dataset</p>',
                              "The per-frame objects carry no occlusion or truncation fields."))

    # parameters
    names = []
    for f in frames:
        for k in f.parameters:
            if k not in names:
                names.append(k)
    coord_names = {}
    pblocks = []
    for name in names:
        ps = [f.parameters[name] for f in frames if name in f.parameters]
        for p in ps[:1]:
            coord_names.setdefault(int(p.get("coord", -1)), name)
        if all("value" in p for p in ps):
            observed = [p["value"] for p in ps]
            expected = _expected(samplers, groups, name)
            what = name
        else:
            # a material rule: no value of its own (the candidates depend on
            # the model); its coordinate against the uniform distribution
            observed = [float(p["u"]) for p in ps]
            expected = [(1, [(k + 0.5) / EXPECTED_POINTS for k in range(EXPECTED_POINTS)])]
            what = name + " (u)"
        uri = param_plot(what, observed, expected, len(ps))
        pblocks.append(_img("param-" + _slug(name), uri, "parameter " + name))
    note = ("Blue: the frames' values; red: the distribution the scenario gives the split and "
            "variant (the C library's mapping of evenly spaced coordinates, "
            "<code>sp_sampler_param_map</code>), scaled to the number of frames.  Material rules "
            "have no distribution of their own (their candidates depend on the model): their "
            "coordinate u is shown against the uniform distribution.")
    mismatch = _scenario_check(dataset, scenario)
    if mismatch:
        note += ' <span id="scenario-mismatch" class="missing">%s</span>' % html.escape(mismatch)
    if dist_note:
        note += ' <span id="distribution-missing" class="missing">%s</span>' % html.escape(dist_note)
    parts.append(_section("parameters", "Scenario parameters",
                          '<div class="params">' + "\n".join(pblocks) + "</div>", note))

    uri, npairs = coordinate_pairs(frames, coord_names)
    if uri:
        parts.append(_section("coordinates", "Sample coordinates",
                              _img("coords", uri, "coordinate pairs"),
                              "Pairs of consecutive coordinates of the sample vectors; the grid: "
                              "the squares of side 2<sup>-m</sup> (4<sup>m</sup> &le; frames) a "
                              "Sobol sequence fills evenly."))
    else:
        parts.append(_section("coordinates", "Sample coordinates",
                              '<p id="coords-missing" class="missing">not in this dataset</p>'))

    title = "synthpipe dataset report: %s" % html.escape(meta0.get("scenario", dataset.root))
    return ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            "<title>%s</title><style>%s</style></head>\n<body>\n<h1 id=\"title\">%s</h1>\n%s\n"
            "</body></html>\n" % (title, CSS, title, "\n".join(parts)))


def _scenario_check(dataset, scenario):
    """A note when the scenario given is not the one a run dataset records
    (docs/format-dataset.md: the manifest's scenario.sha256), else None."""
    rec = dataset.info.get("scenario") if isinstance(dataset.info, dict) else None
    if not scenario or not isinstance(rec, dict) or not rec.get("sha256"):
        return None
    import hashlib
    with open(scenario, "rb") as fh:
        h = hashlib.sha256(fh.read()).hexdigest()
    if h != rec["sha256"]:
        return ("%s is not the scenario this dataset was run from (%s, SHA-256 %s...): the "
                "distributions drawn are those of the file given" % (scenario, rec.get("file", "?"),
                                                                    rec["sha256"][:12]))
    return None


def main(argv=None):
    ap = argparse.ArgumentParser(
        prog="synthpipe report", allow_abbrev=False,
        description="Write a self-contained HTML report of a synthpipe dataset (docs/report.md).")
    ap.add_argument("dataset", metavar="DATASET",
                    help="a `synthpipe run` dataset or a `synthpipe render` output folder")
    ap.add_argument("--out", metavar="FILE.html", help="the page (default DATASET/report.html)")
    ap.add_argument("--scenario", metavar="FILE", help="the scenario the dataset came from")
    ap.add_argument("--db", metavar="DIR", help="the materials database it came from")
    ap.add_argument("--tiles", metavar="N", type=int, default=24,
                    help="frames on the contact sheet (default 24)")
    ap.add_argument("--quiet", action="store_true", help="print nothing but errors")
    a = ap.parse_args(argv)
    if a.tiles < 1:
        ap.error("--tiles must be at least 1")
    if bool(a.scenario) != bool(a.db):
        ap.error("--scenario and --db go together")
    for p, what in ((a.scenario, "scenario"), (a.db, "database folder")):
        if p and not os.path.exists(p):
            print("synthpipe report: %s: no such %s" % (p, what), file=sys.stderr)
            return 2
    try:
        ds = open_dataset(a.dataset)
        page = build(ds, a.scenario, a.db, a.tiles)
    except (DatasetError, ReportError) as e:
        print("synthpipe report: %s" % e, file=sys.stderr)
        return 2
    out = a.out or os.path.join(a.dataset, "report.html")
    tmp = "%s.tmp-%d" % (out, os.getpid())
    try:
        with open(tmp, "w", encoding="utf-8") as fh:
            fh.write(page)
        os.replace(tmp, out)
    except OSError as e:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        print("synthpipe report: %s: %s" % (out, e.strerror or e), file=sys.stderr)
        return 1
    if not a.quiet:
        print("report: %s (%d frames, %d KiB)" % (out, len(ds), (len(page) + 1023) // 1024))
    return 0


if __name__ == "__main__":
    sys.exit(main())
