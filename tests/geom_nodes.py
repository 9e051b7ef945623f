#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""The input nodes that read the shading point and the vector nodes against Blender.

    tests/geom_nodes.py --blender blender --eval build/tests/geom_nodes_eval --work DIR
                        [--tol 1e-4] [--table FILE.md] [-k SUBSTRING]...

1. builds the cases: Geometry (every output), Texture Coordinate (every output), Layer Weight
   and Fresnel (several blends / IORs, with and without a Normal input), Light Path (every
   output; camera rays), Tangent (radial X, Y, Z and the UV map), Object Info, UV Map,
   Attribute (the UV map by name), Bump (linear and curved heights, strengths, distances,
   invert, a Normal input), Normal Map (tangent, object, world, Blender object / world spaces,
   strengths) and Vector Transform (every type x from x to);
2. Blender 3.4 / Cycles renders them all in one scene (tests/blender/geom_oracle.py: a sphere,
   a cube and a plane with unapplied rotation and scale, one seen from the back, a perspective
   camera), one AOV per case;
3. geom_nodes_eval rebuilds every pixel's shading point from the scene Blender exported (the
   hit triangle and Cycles' barycentrics per pixel) and evaluates each case's graph with our
   VM;
4. prints the worst difference per case and fails when any output component differs by more
   than --tol * max(1, |Blender|) (1e-4).

Run by ctest as geom_nodes_blender (label blender; tests/geom_nodes.cmake).  --table writes the
agreement table in Markdown (docs/shader-nodes.md has a copy).
"""

import argparse
import json
import os
import subprocess
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ORACLE = os.path.join(HERE, "blender", "geom_oracle.py")


def case(cid, nodes, probe, links=()):
    """nodes: [(id, type, props, inputs[, image])]."""
    return {"id": cid,
            "nodes": [{"id": n[0], "type": n[1], "props": n[2] if len(n) > 2 else {},
                       "inputs": n[3] if len(n) > 3 else {},
                       "image": n[4] if len(n) > 4 else None} for n in nodes],
            "links": [list(x) for x in links], "probe": probe}


def write_png(path, rgb):
    """An 8-bit RGB PNG (rgb: (h, w, 3) uint8, top row first), written with zlib only."""
    import struct
    import zlib
    h, w, _ = rgb.shape
    raw = b"".join(b"\0" + rgb[r].tobytes() for r in range(h))

    def chunk(tag, data):
        c = struct.pack(">I", len(data)) + tag + data
        return c + struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF)
    png = (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)) +
           chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b""))
    with open(path, "wb") as f:
        f.write(png)


IMAGE = "sp_tex.png"  # written into the graphs folder by main()


def image_cases(image_path):
    """Image Texture: every interpolation x extension on the UV map scaled to [-0.8, 1.8]
    (outside the image on every side), the projections on the Generated coordinates."""
    cases = []
    uvs = [("uv", "UVMap", {"uv_map": "UVMap"}),
           ("sc", "VectorMath", {"operation": "MULTIPLY_ADD"},
            {"Vector_001": [2.6, 2.6, 1.0], "Vector_002": [-0.8, -0.8, 0.0]})]
    uv_links = [("uv.UV", "sc.Vector"), ("sc.Vector", "t.Vector")]
    for interp in ["Linear", "Closest", "Cubic", "Smart"]:
        for ext in ["REPEAT", "EXTEND", "CLIP"]:
            for o in ["Color", "Alpha"]:
                if o == "Alpha" and ext != "CLIP":
                    continue  # 1 everywhere: an RGB image
                c = case("image_%s_%s_%s" % (interp.lower(), ext.lower(), o.lower()),
                         uvs + [("t", "TexImage", {"interpolation": interp,
                                                   "extension": ext}, {},
                                 [image_path, "sRGB"])],
                         "t." + o, uv_links)
                if ext == "CLIP" and o == "Color":
                    # the colour is divided by the filtered alpha: where that is float rounding
                    # noise (a cubic weight that is 0 in exact arithmetic, ~1e-8), so is the
                    # colour; compared where Blender's alpha is at least 1e-6
                    c["mask"] = ("image_%s_clip_alpha" % interp.lower(), 1e-6)
                cases.append(c)
    for proj, blend in [("BOX", 0.0), ("BOX", 0.25), ("BOX", 1.0), ("SPHERE", 0.0),
                        ("TUBE", 0.0)]:
        cases.append(case("image_%s_%g" % (proj.lower(), blend),
                          [("tc", "TexCoord"),
                           ("t", "TexImage", {"projection": proj, "projection_blend": blend,
                                              "interpolation": "Linear", "extension": "REPEAT"},
                            {}, [image_path, "Non-Color"])],
                          "t.Color", [("tc.Generated", "t.Vector")]))
    return cases


def gen_cases():
    cases = []
    for o in ["Position", "Normal", "Tangent", "True Normal", "Incoming", "Parametric",
              "Backfacing"]:
        cases.append(case("geometry_" + o.lower().replace(" ", "_"), [("a", "NewGeometry")],
                          "a." + o))
    for o in ["Generated", "Normal", "UV", "Object", "Camera", "Window", "Reflection"]:
        cases.append(case("texcoord_" + o.lower(), [("a", "TexCoord")], "a." + o))
    for b in [0.0, 0.2, 0.5, 0.75, 0.95, 1.0]:
        for o in ["Fresnel", "Facing"]:
            c = case("layerweight_%s_%g" % (o.lower(), b),
                     [("a", "LayerWeight", {}, {"Blend": b})], "a." + o)
            if o == "Facing" and b == 1.0:
                # Facing = 1 - |cos|^50000 (Blend clamped to 1 - 1e-5): one float32 ulp of the
                # cosine (6e-8 near 0.95) moves the result by up to 50000 * 0.04 * 6e-8 / 0.95
                # = 1.3e-4 where |cos|^50000 is ~0.04; allowed: 2 ulps' worth
                c["tol"] = 3e-4
            cases.append(c)
    for o in ["Fresnel", "Facing"]:  # the Normal input: the true normal
        cases.append(case("layerweight_%s_ng" % o.lower(),
                          [("g", "NewGeometry"), ("a", "LayerWeight", {}, {"Blend": 0.3})],
                          "a." + o, [("g.True Normal", "a.Normal")]))
    for ior in [1.0, 1.1, 1.45, 2.5, 0.7]:
        cases.append(case("fresnel_%g" % ior, [("a", "Fresnel", {}, {"IOR": ior})], "a.Fac"))
    cases.append(case("fresnel_ng", [("g", "NewGeometry"), ("a", "Fresnel", {}, {"IOR": 1.6})],
                      "a.Fac", [("g.True Normal", "a.Normal")]))
    for o in ["Is Camera Ray", "Is Shadow Ray", "Is Diffuse Ray", "Is Glossy Ray",
              "Is Singular Ray", "Is Reflection Ray", "Is Transmission Ray", "Ray Length",
              "Ray Depth", "Diffuse Depth", "Glossy Depth", "Transparent Depth",
              "Transmission Depth"]:
        cases.append(case("lightpath_" + o.lower().replace(" ", "_"), [("a", "LightPath")],
                          "a." + o))
    for ax in ["X", "Y", "Z"]:
        c = case("tangent_radial_" + ax.lower(),
                 [("a", "Tangent", {"direction_type": "RADIAL", "axis": ax})], "a.Tangent")
        if ax != "Z":
            # the plane (object 2) lies in its object's XY plane: the tangent around X or Y
            # is along its normal, and cross(N, normalize(cross(T, N))) is rounding noise
            # (a different direction in Blender and here)
            c["exclude_objects"] = [2]
        cases.append(c)
    cases.append(case("tangent_uvmap", [("a", "Tangent", {"direction_type": "UV_MAP",
                                                           "uv_map": "UVMap"})], "a.Tangent"))
    for o in ["Location", "Color", "Alpha", "Object Index", "Material Index", "Random"]:
        cases.append(case("objectinfo_" + o.lower().replace(" ", "_"), [("a", "ObjectInfo")],
                          "a." + o))
    cases.append(case("uvmap_named", [("a", "UVMap", {"uv_map": "UVMap"})], "a.UV"))
    cases.append(case("uvmap_default", [("a", "UVMap", {"uv_map": ""})], "a.UV"))
    for o in ["Color", "Vector", "Fac", "Alpha"]:
        cases.append(case("attribute_uvmap_" + o.lower(),
                          [("a", "Attribute", {"attribute_type": "GEOMETRY",
                                               "attribute_name": "UVMap"})], "a." + o))
        # the colour attribute (the cube has none: Cycles' missing attribute)
        cases.append(case("attribute_color_" + o.lower(),
                          [("a", "Attribute", {"attribute_type": "GEOMETRY",
                                               "attribute_name": "Col"})], "a." + o))

    # Bump: heights from the position (world), linear and curved
    lin = [("g", "NewGeometry"),
           ("h", "VectorMath", {"operation": "DOT_PRODUCT"}, {"Vector_001": [0.3, 0.5, -0.2]})]
    lin_links = [("g.Position", "h.Vector")]
    quad = [("g", "NewGeometry"), ("h", "VectorMath", {"operation": "DOT_PRODUCT"})]
    quad_links = [("g.Position", "h.Vector"), ("g.Position", "h.Vector_001")]
    for tag, hn, hl in [("linear", lin, lin_links), ("curved", quad, quad_links)]:
        for s, d, inv in [(1.0, 1.0, False), (0.5, 0.1, False), (1.0, 0.3, True),
                          (0.0, 1.0, False), (2.0, 0.2, False)]:
            cases.append(case("bump_%s_s%g_d%g%s" % (tag, s, d, "_inv" if inv else ""),
                              hn + [("b", "Bump", {"invert": inv},
                                     {"Strength": s, "Distance": d})],
                              "b.Normal", hl + [("h.Value", "b.Height")]))
    cases.append(case("bump_linear_normal_in",
                      lin + [("b", "Bump", {"invert": False}, {"Strength": 0.8, "Distance": 0.5})],
                      "b.Normal", lin_links + [("h.Value", "b.Height"),
                                               ("g.True Normal", "b.Normal")]))

    # Normal Map
    for sp in ["TANGENT", "OBJECT", "WORLD", "BLENDER_OBJECT", "BLENDER_WORLD"]:
        for s, col in [(1.0, [0.6, 0.45, 0.8, 1.0]), (0.5, [0.3, 0.7, 0.6, 1.0]),
                       (1.0, [0.5, 0.5, 1.0, 1.0])]:
            props = {"space": sp}
            if sp == "TANGENT":
                props["uv_map"] = "UVMap"
            cases.append(case("normalmap_%s_s%g_%g_%g_%g" % (sp.lower(), s, *col[:3]),
                              [("a", "NormalMap", props, {"Strength": s, "Color": col})],
                              "a.Normal"))

    # Vector Transform: the position (varies over the image) through every conversion
    for vt in ["POINT", "VECTOR", "NORMAL"]:
        for fr in ["WORLD", "OBJECT", "CAMERA"]:
            for to in ["WORLD", "OBJECT", "CAMERA"]:
                cases.append(case("vectortransform_%s_%s_%s" % (vt.lower(), fr.lower(),
                                                                to.lower()),
                                  [("g", "NewGeometry"),
                                   ("a", "VectorTransform", {"vector_type": vt,
                                                             "convert_from": fr,
                                                             "convert_to": to})],
                                  "a.Vector", [("g.Position", "a.Vector")]))
    return cases


def fmt(v):
    if isinstance(v, bool):
        return "1" if v else "0"
    if isinstance(v, np.ndarray):
        v = v.tolist()
    if isinstance(v, (list, tuple)):
        return " ".join(repr(float(x)) for x in v)
    if isinstance(v, (int, float)):
        return repr(float(v))
    return str(v)


def graph_xml(c):
    """The case as a material graph (docs/format-graph.md) ending in an Emission of the probe."""
    out = ['<graph format="1">']
    for n in c["nodes"]:
        out.append('  <node id="%s" type="%s">' % (n["id"], n["type"]))
        for k, v in n["props"].items():
            out.append('    <prop name="%s" value="%s"/>' % (k, fmt(v)))
        for k, v in n["inputs"].items():
            out.append('    <input name="%s" value="%s"/>' % (k, fmt(v)))
        if n.get("image"):
            cs = {"sRGB": "srgb", "Non-Color": "non-color", "Linear": "linear"}[n["image"][1]]
            out.append('    <image file="%s" colorspace="%s"/>' % (
                os.path.basename(n["image"][0]), cs))
        out.append("  </node>")
    out.append('  <node id="sp_emit" type="Emission">')
    out.append('    <input name="Strength" value="1"/>')
    out.append("  </node>")
    for a, b in c["links"]:
        out.append('  <link from="%s" to="%s"/>' % (a, b))
    out.append('  <link from="%s" to="sp_emit.Color"/>' % c["probe"])
    out.append('  <output surface="sp_emit.Emission"/>')
    out.append("</graph>")
    return "\n".join(out) + "\n"


def run(cmd):
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if r.returncode != 0:
        sys.stdout.write(r.stdout[-6000:])
        raise SystemExit("geom_nodes: failed (%d): %s" % (r.returncode, " ".join(cmd)))
    return r.stdout


def write_eval_input(path, d, cases, gdir, sel):
    nobj = len([k for k in d.files if k.endswith("/matrix") and k.startswith("obj")])
    with open(path, "w") as f:
        p = d["cam/params"]
        f.write("camera %s %r %r %d %d\n" % (fmt(d["cam/matrix"].reshape(-1)), float(p[0]),
                                           float(p[1]), int(p[2]), int(p[3])))
        for i in range(nobj):
            co, no, uv = d["obj%d/co" % i], d["obj%d/no" % i], d["obj%d/uv" % i]
            col = d["obj%d/col" % i] if "obj%d/col" % i in d.files else None
            f.write("object %d %s %d\n%s\n" % (len(co), str(d["obj%d/name" % i]),
                                              col is not None,
                                              fmt(d["obj%d/matrix" % i].reshape(-1))))
            for t in range(len(co)):
                f.write("%s %s %s%s\n" % (fmt(co[t].reshape(-1)), fmt(no[t].reshape(-1)),
                                          fmt(uv[t].reshape(-1)),
                                          "" if col is None else " " + fmt(col[t].reshape(-1))))
        for c in cases:
            g = os.path.join(gdir, c["id"] + ".xml")
            with open(g, "w") as gf:
                gf.write(graph_xml(c))
            f.write("case %s %s\n" % (c["id"], g))
        obj, tri, bary = d["px/obj"], d["px/tri"], d["px/bary"]
        for i in sel:
            f.write("pixel %d %d %r %r\n" % (obj[i], tri[i], float(bary[i, 0]),
                                             float(bary[i, 1])))


def read_eval_output(path):
    out = {}
    with open(path) as f:
        lines = f.read().split("\n")
    i = 0
    while i < len(lines):
        if not lines[i].strip():
            i += 1
            continue
        _, cid, n = lines[i].split()
        n = int(n)
        out[cid] = np.array([[float(x) for x in l.split()] for l in lines[i + 1:i + 1 + n]],
                            np.float32).reshape(n, 3)
        i += 1 + n
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--blender", required=True)
    ap.add_argument("--eval", required=True)
    ap.add_argument("--work", required=True)
    ap.add_argument("--tol", type=float, default=1e-4)
    ap.add_argument("--table", default=None)
    ap.add_argument("-k", action="append", default=[])
    args = ap.parse_args()
    os.makedirs(args.work, exist_ok=True)
    gdir = os.path.join(args.work, "graphs")
    os.makedirs(gdir, exist_ok=True)
    rng = np.random.default_rng(7)
    image_path = os.path.join(gdir, IMAGE)
    write_png(image_path, rng.integers(0, 256, (5, 7, 3)).astype(np.uint8))
    cases = gen_cases() + image_cases(image_path)
    if args.k:
        cases = [c for c in cases if any(k in c["id"] for k in args.k)]
    spec = os.path.join(args.work, "cases.json")
    with open(spec, "w") as f:
        json.dump({"cases": cases}, f)
    npz = os.path.join(args.work, "blender.npz")
    run([args.blender, "-b", "--factory-startup", "--python-exit-code", "1", "-P", ORACLE,
         "--", "--spec", spec, "--out", npz, "--work", args.work])
    d = np.load(npz)
    obj = d["px/obj"]
    sel = np.nonzero(obj >= 0)[0]
    ein = os.path.join(args.work, "eval_in.txt")
    eout = os.path.join(args.work, "eval_out.txt")
    write_eval_input(ein, d, cases, gdir, sel)
    run([args.eval, ein, eout])
    ours = read_eval_output(eout)

    # self-check: our position against Blender's Geometry Position is a case; the pixels of
    # every object must be there
    counts = np.bincount(obj[sel], minlength=3)
    print("geom_nodes: %d cases, %d pixels (per object %s)" % (len(cases), len(sel),
                                                              counts.tolist()))
    if (counts == 0).any():
        raise SystemExit("geom_nodes: an object is not seen")
    rows, bad = [], 0
    for c in cases:
        keep = ~np.isin(obj[sel], c.get("exclude_objects", []))
        if c.get("mask"):
            keep &= d["case/" + c["mask"][0]][sel][:, 0] >= c["mask"][1]
        b = d["case/" + c["id"]][sel][keep]
        o = ours[c["id"]][keep]
        nan_b, nan_o = np.isnan(b), np.isnan(o)
        diff = np.where(nan_b & nan_o, 0.0, np.abs(o.astype(np.float64) - b))
        diff = np.where(nan_b ^ nan_o, np.inf, diff)
        scaled = diff / np.maximum(1.0, np.abs(b))
        worst = np.unravel_index(np.argmax(scaled), scaled.shape)
        nfail = int((scaled > c.get("tol", args.tol)).any(1).sum())
        px = sel[keep][worst[0]]
        rows.append((c["id"], float(diff.max()), float(scaled.max()), nfail))
        flag = "FAIL" if nfail else "ok"
        print("%-44s max abs %.3g scaled %.3g beyond %d/%d %s (pixel %d obj %d: ours %s "
              "blender %s)" % (c["id"], diff.max(), scaled.max(), nfail, len(b), flag, px,
                               obj[px], o[worst[0]].tolist(), b[worst[0]].tolist()))
        bad += nfail > 0
    if args.table:
        with open(args.table, "w") as f:
            f.write("| case | max abs diff | max scaled diff |\n|---|---:|---:|\n")
            for cid, a, s, _ in rows:
                f.write("| %s | %.2g | %.2g |\n" % (cid, a, s))
    if bad:
        raise SystemExit("geom_nodes: %d of %d cases differ from Blender beyond %g" % (
            bad, len(cases), args.tol))
    print("geom_nodes: all %d cases agree within %g" % (len(cases), args.tol))


if __name__ == "__main__":
    main()
