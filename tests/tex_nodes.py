#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""The procedural texture nodes (native/src/render/shader/tex_procedural.c) against Blender.

    tests/tex_nodes.py --blender blender --tex-eval build/tests/tex_eval --work DIR
                       [--tol 1e-4] [--table FILE.md] [-k NODE]...

1. builds the cases: every texture node, every value of every enum prop at least once, with
   fractional detail, non-zero distortion, clamped and unusual parameters; the same test points
   for all (small, negative, lattice-aligned, up to |x| = 1e5 before the node's Scale);
2. Blender 3.4 / Cycles evaluates them (tests/blender/node_oracle.py, one render);
3. tex_eval evaluates them with our functions;
4. for every node, prints the number of cases and points and the worst |ours - Blender| over all
   cases, points and output components (with the case, output and point), and fails when any
   exceeds --tol (1e-4).  NaN must match NaN.

Run by ctest as tex_nodes_blender (label blender; tests/tex_nodes.cmake).  --table writes the
agreement table in Markdown (docs/shader-nodes.md has a copy).
"""

import argparse
import json
import os
import subprocess
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ORACLE = os.path.join(HERE, "blender", "node_oracle.py")

# The Blender input sockets of each node, in order, with the count of values (colours: 4).
INPUTS = {
    "ShaderNodeTexNoise": ["Scale", "Detail", "Roughness", "Distortion"],
    "ShaderNodeTexVoronoi": ["Scale", "Smoothness", "Exponent", "Randomness"],
    "ShaderNodeTexMusgrave": ["Scale", "Detail", "Dimension", "Lacunarity", "Offset", "Gain"],
    "ShaderNodeTexWave": ["Scale", "Distortion", "Detail", "Detail Scale", "Detail Roughness",
                          "Phase Offset"],
    "ShaderNodeTexMagic": ["Scale", "Distortion"],
    "ShaderNodeTexBrick": ["Color1", "Color2", "Mortar", "Scale", "Mortar Size",
                           "Mortar Smooth", "Bias", "Brick Width", "Row Height"],
    "ShaderNodeTexChecker": ["Color1", "Color2", "Scale"],
    "ShaderNodeTexGradient": [],
    "ShaderNodeTexWhiteNoise": [],
}
OUTPUTS = {
    "ShaderNodeTexNoise": ["Fac", "Color"],
    "ShaderNodeTexVoronoi": ["Distance", "Color", "Position", "W", "Radius"],
    "ShaderNodeTexMusgrave": ["Fac"],
    "ShaderNodeTexWave": ["Fac", "Color"],
    "ShaderNodeTexMagic": ["Fac", "Color"],
    "ShaderNodeTexBrick": ["Fac", "Color"],
    "ShaderNodeTexChecker": ["Fac", "Color"],
    "ShaderNodeTexGradient": ["Fac", "Color"],
    "ShaderNodeTexWhiteNoise": ["Value", "Color"],
}
SHORT = {k: k[len("ShaderNodeTex"):] for k in INPUTS}


def f32(x):
    return float(np.float32(x))


def points(rng):
    """The test points (x, y, z, w), float32 values."""
    groups = [
        rng.uniform(-4, 4, (192, 4)),
        rng.uniform(-60, 60, (24, 4)),
        rng.uniform(-2000, 2000, (12, 4)),
        rng.choice([-1, 1], (8, 4)) * rng.uniform(1e4, 1e5, (8, 4)),
        rng.uniform(-0.01, 0.01, (8, 4)),
        # lattice-aligned: integers and halves
        rng.integers(-5, 6, (6, 4)).astype(np.float64),
        rng.integers(-10, 11, (6, 4)) * 0.5,
    ]
    p = np.concatenate(groups).astype(np.float32)
    return p


def gen_cases(rng):
    cases = []

    def add(node, props, inputs, tag, pts=None):
        cid = "%s_%s" % (SHORT[node].lower(), tag)
        ins = {k: (list(map(f32, v)) if isinstance(v, (list, tuple)) else f32(v))
               for k, v in inputs.items()}
        assert sorted(ins) == sorted(INPUTS[node]), (cid, sorted(ins))
        bind = {"Vector": "xyz"}
        if node in ("ShaderNodeTexNoise", "ShaderNodeTexVoronoi", "ShaderNodeTexMusgrave",
                    "ShaderNodeTexWhiteNoise"):
            bind["W"] = "w"
        c = {"id": cid, "node": node, "props": props, "inputs": ins, "bind": bind,
             "outputs": OUTPUTS[node]}
        if pts is not None:
            c["points"] = np.asarray(pts, np.float32).tolist()
        cases.append(c)

    def near_lattice(steps, n=160):
        """Points within a few ulps (and up to 5e-6) of the planes x_i = k * steps[i]."""
        k = rng.integers(-6, 7, (n, 4)).astype(np.float64)
        delta = rng.choice([0.0, 1e-7, -1e-7, 1e-6, -1e-6, 2e-6, -2e-6, 4e-6], (n, 4))
        delta = np.where(rng.random((n, 4)) < 0.3, rng.uniform(-5e-6, 5e-6, (n, 4)), delta)
        p = k * np.asarray(steps, np.float64) + delta
        # and some far away
        p[: n // 8] *= 997.0
        return p

    dims = ["1D", "2D", "3D", "4D"]
    # Noise: per dimension, four parameter sets
    noise_sets = [
        dict(Scale=5.0, Detail=2.0, Roughness=0.5, Distortion=0.0),
        dict(Scale=1.7, Detail=3.6, Roughness=0.72, Distortion=0.9),
        dict(Scale=0.37, Detail=0.0, Roughness=1.4, Distortion=-2.5),   # roughness clamped
        dict(Scale=11.0, Detail=15.5, Roughness=0.3, Distortion=0.15),  # detail clamped to 15
    ]
    for d in dims:
        for i, s in enumerate(noise_sets):
            add("ShaderNodeTexNoise", {"noise_dimensions": d}, s, "%s_%d" % (d, i))

    # Voronoi: every feature, every metric, every dimension
    feats = ["F1", "F2", "SMOOTH_F1", "DISTANCE_TO_EDGE", "N_SPHERE_RADIUS"]
    metrics = ["EUCLIDEAN", "MANHATTAN", "CHEBYCHEV", "MINKOWSKI"]
    k = 0
    for d in dims:
        for f in feats:
            for m in (metrics if f in ("F1", "F2", "SMOOTH_F1") else ["EUCLIDEAN"]):
                k += 1
                s = dict(Scale=[5.0, 2.3, 0.8, 13.0][k % 4],
                         Smoothness=[1.0, 0.35, 0.8, 2.5][k % 4],
                         Exponent=[0.5, 1.5, 3.0, 0.75][(k // 4) % 4],
                         Randomness=[1.0, 0.6, 0.25, 1.3][(k // 2) % 4])
                add("ShaderNodeTexVoronoi", {"voronoi_dimensions": d, "feature": f,
                                             "distance": m}, s, "%s_%s_%s" % (d, f, m))

    # Voronoi on the lattice (randomness 0: ties between equally near points), smoothness 0
    # (Blender's division by zero), negative scale
    for d in dims:
        add("ShaderNodeTexVoronoi", {"voronoi_dimensions": d, "feature": "F2",
                                     "distance": "EUCLIDEAN"},
            dict(Scale=2.0, Smoothness=1.0, Exponent=1.0, Randomness=0.0), "%s_F2_grid" % d)
        add("ShaderNodeTexVoronoi", {"voronoi_dimensions": d, "feature": "SMOOTH_F1",
                                     "distance": "EUCLIDEAN"},
            dict(Scale=3.0, Smoothness=0.0, Exponent=1.0, Randomness=0.8), "%s_SMOOTH_s0" % d)
        add("ShaderNodeTexVoronoi", {"voronoi_dimensions": d, "feature": "F1",
                                     "distance": "MINKOWSKI"},
            dict(Scale=-4.0, Smoothness=1.0, Exponent=6.0, Randomness=0.9), "%s_F1_negscale" % d)
    for d in dims:
        add("ShaderNodeTexNoise", {"noise_dimensions": d},
            dict(Scale=-3.0, Detail=1.25, Roughness=0.0, Distortion=40.0), "%s_negscale" % d)

    # Musgrave: every type and dimension
    types = ["MULTIFRACTAL", "FBM", "HYBRID_MULTIFRACTAL", "RIDGED_MULTIFRACTAL", "HETERO_TERRAIN"]
    k = 0
    for d in dims:
        for t in types:
            k += 1
            s = dict(Scale=[5.0, 1.3, 2.7, 0.6][k % 4], Detail=[2.0, 4.5, 7.25, 0.5][k % 4],
                     Dimension=[2.0, 0.8, 1.3, 0.0][(k // 2) % 4],
                     Lacunarity=[2.0, 1.7, 2.6, 3.1][(k // 3) % 4],
                     Offset=[0.0, 1.0, 0.4, -0.3][k % 4], Gain=[1.0, 2.5, 0.6, 4.0][(k // 2) % 4])
            add("ShaderNodeTexMusgrave", {"musgrave_dimensions": d, "musgrave_type": t}, s,
                "%s_%s" % (d, t))

    for t in types:
        add("ShaderNodeTexMusgrave", {"musgrave_dimensions": "3D", "musgrave_type": t},
            dict(Scale=3.0, Detail=15.0, Dimension=-1.0, Lacunarity=0.0, Offset=0.7, Gain=1.5),
            "3D_%s_clamped" % t)

    # Wave: every type, direction and profile
    k = 0
    for wt, dirs in (("BANDS", ["X", "Y", "Z", "DIAGONAL"]), ("RINGS", ["X", "Y", "Z", "SPHERICAL"])):
        for dr in dirs:
            for prof in ("SIN", "SAW", "TRI"):
                k += 1
                props = {"wave_type": wt, "wave_profile": prof,
                         "bands_direction": dr if wt == "BANDS" else "X",
                         "rings_direction": dr if wt == "RINGS" else "X"}
                s = {"Scale": [5.0, 0.7, 2.2][k % 3], "Distortion": [0.0, 3.5, -1.2, 12.0][k % 4],
                     "Detail": [2.0, 3.3, 0.0, 6.75][(k // 2) % 4],
                     "Detail Scale": [1.0, 2.5, 0.4][k % 3],
                     "Detail Roughness": [0.5, 0.8, 1.0, 0.2][(k // 3) % 4],
                     "Phase Offset": [0.0, 1.3, -4.0][(k // 2) % 3]}
                add("ShaderNodeTexWave", props, s, "%s_%s_%s" % (wt, dr, prof))

    # Magic: every depth 0..10
    for depth in range(11):
        s = {"Scale": [5.0, 1.4, 0.3, 8.0][depth % 4],
             "Distortion": [1.0, 2.7, 0.0, -1.5, 0.4][depth % 5]}
        add("ShaderNodeTexMagic", {"turbulence_depth": depth}, s, "depth%d" % depth)

    # Brick
    brick_sets = [
        ({"offset": 0.5, "offset_frequency": 2, "squash": 1.0, "squash_frequency": 2},
         {"Scale": 5.0, "Mortar Size": 0.02, "Mortar Smooth": 0.1, "Bias": 0.0,
          "Brick Width": 0.5, "Row Height": 0.25}),
        ({"offset": 0.3, "offset_frequency": 3, "squash": 0.6, "squash_frequency": 2},
         {"Scale": 2.3, "Mortar Size": 0.05, "Mortar Smooth": 0.0, "Bias": 0.3,
          "Brick Width": 0.8, "Row Height": 0.3}),
        ({"offset": 1.0, "offset_frequency": 1, "squash": 2.5, "squash_frequency": 3},
         {"Scale": 0.9, "Mortar Size": 0.12, "Mortar Smooth": 0.7, "Bias": -0.4,
          "Brick Width": 1.3, "Row Height": 0.45}),
        ({"offset": 0.0, "offset_frequency": 5, "squash": 1.4, "squash_frequency": 1},
         {"Scale": 11.0, "Mortar Size": 0.0, "Mortar Smooth": 1.0, "Bias": 0.9,
          "Brick Width": 0.25, "Row Height": 0.6}),
    ]
    for i, (props, s) in enumerate(brick_sets):
        s = dict(s, Color1=[0.8, 0.2, 0.1, 1.0], Color2=[0.1, 0.6, 0.3, 1.0],
                 Mortar=[0.05, 0.07, 0.9, 1.0])
        add("ShaderNodeTexBrick", props, s, "%d" % i)
        sc = s["Scale"]
        add("ShaderNodeTexBrick", props, s, "%d_edges" % i,
            pts=near_lattice([s["Brick Width"] / sc / 2, s["Row Height"] / sc, 1.0, 1.0]))

    # Checker
    for i, sc in enumerate([5.0, 1.0, 0.37, 13.0]):
        add("ShaderNodeTexChecker", {}, {"Scale": sc, "Color1": [0.9, 0.1, 0.3, 1.0],
                                         "Color2": [0.2, 0.7, 0.4, 1.0]}, "%d" % i)
        add("ShaderNodeTexChecker", {}, {"Scale": sc, "Color1": [0.9, 0.1, 0.3, 1.0],
                                         "Color2": [0.2, 0.7, 0.4, 1.0]}, "%d_edges" % i,
            pts=near_lattice([1.0 / sc] * 4))

    # Gradient: every type
    for t in ["LINEAR", "QUADRATIC", "EASING", "DIAGONAL", "RADIAL", "QUADRATIC_SPHERE",
              "SPHERICAL"]:
        add("ShaderNodeTexGradient", {"gradient_type": t}, {}, t)
        v = rng.normal(size=(96, 4))
        v[:, :3] /= np.linalg.norm(v[:, :3], axis=1, keepdims=True)  # on the unit sphere
        v = np.concatenate([v, near_lattice([1.0, 1.0, 1.0, 1.0], 64) / 997.0])
        add("ShaderNodeTexGradient", {"gradient_type": t}, {}, t + "_edges", pts=v)

    # White noise: every dimension
    for d in dims:
        add("ShaderNodeTexWhiteNoise", {"noise_dimensions": d}, {}, d)
    return cases


REL = 2e-6


def ulp32(x):
    return np.spacing(np.abs(np.asarray(x, np.float32))).astype(np.float64)


def tolerance(c, cpts, b, tol):
    """Per point (rows of b), the allowed |ours - Blender|: tol (1e-4), except where float32
    cannot resolve tol (see docs/shader-nodes.md, "Agreement"):
      - REL (2e-6) times |Blender's value| (matters for |value| > 50: Musgrave's products of
        up to 15 octaves reach thousands, where 1e-4 is a few ulps; Blender's own SSE4.1 and
        AVX2 kernels differ there by up to 1.3e-6 relative);
      - Wave: 4 ulps of the band phase n (~ 20 |p| scale + |phase| + |distortion|) times the
        profile's slope (SIN 0.5, SAW 1 / 2pi, TRI 1 / pi): one ulp of n at |n| > 4096 moves
        TRI by more than 1e-4."""
    t = np.maximum(tol, REL * np.nanmax(np.abs(b), axis=1))
    if c["node"] == "ShaderNodeTexWave":
        pr = c["props"]
        p = cpts[:, :3].astype(np.float64) * c["inputs"]["Scale"]
        if pr["wave_type"] == "BANDS":
            n = {"X": 20 * p[:, 0], "Y": 20 * p[:, 1], "Z": 20 * p[:, 2],
                 "DIAGONAL": 10 * p.sum(1)}[pr["bands_direction"]]
        else:
            mask = {"X": [0, 1, 1], "Y": [1, 0, 1], "Z": [1, 1, 0],
                    "SPHERICAL": [1, 1, 1]}[pr["rings_direction"]]
            n = 20 * np.linalg.norm(p * mask, axis=1)
        m = np.abs(n) + abs(c["inputs"]["Phase Offset"]) + abs(c["inputs"]["Distortion"])
        slope = {"SIN": 0.5, "SAW": 1 / (2 * np.pi), "TRI": 1 / np.pi}[pr["wave_profile"]]
        t = np.maximum(t, 4.0 * slope * ulp32(m))
    return t


def case_points(c, pts):
    return np.asarray(c["points"], np.float32) if "points" in c else pts


def write_c_cases(path, cases, pts_default):
    with open(path, "w") as f:
        for c in cases:
            pts = case_points(c, pts_default)
            f.write("case %s %s %d\n" % (c["id"], c["node"], len(pts)))
            for k, v in c["props"].items():
                f.write("prop %s %s\n" % (k, v))
            for k, v in c["inputs"].items():
                vals = v if isinstance(v, list) else [v]
                f.write("in %s %s\n" % (k.replace(" ", "_"), " ".join(float(x).hex() for x in vals)))
            for o in c["outputs"]:
                f.write("out %s\n" % o)
            for p in pts:
                f.write("pt %s\n" % " ".join(float(x).hex() for x in p))
            f.write("end\n")


def read_c_values(path, cases, pts_default):
    ncomp = {"Color": 3, "Position": 3}
    res, cur, rows = {}, None, []

    def flush():
        if cur is None:
            return
        c = cases_by_id[cur]
        a = np.array(rows, np.float64)
        npts = len(case_points(c, pts_default))
        if a.shape[0] != npts:
            raise SystemExit("tex_eval: case %s has %d rows, expected %d" % (cur, a.shape[0], npts))
        col = 0
        for o in c["outputs"]:
            n = ncomp.get(o, 1)
            res[cur + "/" + o] = a[:, col] if n == 1 else a[:, col:col + n]
            col += n

    cases_by_id = {c["id"]: c for c in cases}
    with open(path) as f:
        for line in f:
            if line.startswith("case "):
                flush()
                cur, rows = line.split()[1], []
            else:
                rows.append([float.fromhex(t) for t in line.split()])
    flush()
    return res


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--blender", default="blender")
    ap.add_argument("--tex-eval", required=True)
    ap.add_argument("--work", required=True)
    ap.add_argument("--tol", type=float, default=1e-4)
    ap.add_argument("--table", help="write the agreement table (Markdown) here")
    ap.add_argument("-k", action="append", help="only nodes whose short name matches")
    ap.add_argument("--cpu-kernel", default="auto",
                    help="Cycles CPU kernel of the oracle (node_oracle.py --cpu-kernel)")
    ap.add_argument("--no-spread", action="store_true",
                    help="do not render a second time with Cycles' SSE4.1 kernel (the table's "
                    "column 'Blender SSE4.1 vs auto': how much Blender differs from itself)")
    args = ap.parse_args()
    os.makedirs(args.work, exist_ok=True)

    rng = np.random.default_rng(20261217)
    pts = points(rng)
    cases = gen_cases(rng)
    if args.k:
        cases = [c for c in cases if any(k.lower() in c["id"] for k in args.k)]

    spec = os.path.join(args.work, "cases.json")
    with open(spec, "w") as f:
        json.dump({"points": pts.tolist(), "cases": cases}, f)
    ref = os.path.join(args.work, "blender.npz")
    cmd = [args.blender, "-b", "--factory-startup", "--python-exit-code", "1", "-P", ORACLE,
           "--", "--cpu-kernel", args.cpu_kernel,
           "--spec", spec, "--out", ref, "--work", os.path.join(args.work, "oracle")]
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if r.returncode != 0:
        sys.stdout.write(r.stdout[-4000:])
        raise SystemExit("Blender oracle failed (exit %d)" % r.returncode)
    blender = np.load(ref)
    spread = None
    if not args.no_spread:
        ref2 = os.path.join(args.work, "blender_sse41.npz")
        base = [x for x in cmd[:-4] if x not in ("--cpu-kernel", args.cpu_kernel)]
        r = subprocess.run(base + ["--out", ref2, "--cpu-kernel", "sse41", "--work",
                                       os.path.join(args.work, "oracle_sse41")],
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        if r.returncode != 0:
            sys.stdout.write(r.stdout[-4000:])
            raise SystemExit("Blender oracle (SSE4.1 kernel) failed (exit %d)" % r.returncode)
        spread = np.load(ref2)

    ctxt = os.path.join(args.work, "cases.txt")
    cout = os.path.join(args.work, "ours.txt")
    write_c_cases(ctxt, cases, pts)
    r = subprocess.run([args.tex_eval, ctxt, cout])
    if r.returncode != 0:
        raise SystemExit("tex_eval failed (exit %d)" % r.returncode)
    ours = read_c_values(cout, cases, pts)

    # per node: worst |diff|
    worst = {}
    failures = 0
    for c in cases:
        node = SHORT[c["node"]]
        w = worst.setdefault(node, {"cases": 0, "points": 0, "max": 0.0, "where": "-",
                                    "ulp_limited": 0, "max_in_range": 0.0, "spread": 0.0})
        cpts = case_points(c, pts)
        w["cases"] += 1
        w["points"] += len(cpts)
        bp = blender[c["id"] + "/points"]
        if not np.array_equal(bp, cpts):
            raise SystemExit("oracle points of %s differ from the test points" % c["id"])
        for o in c["outputs"]:
            b = blender[c["id"] + "/" + o].astype(np.float64)
            a = ours[c["id"] + "/" + o]
            if spread is not None:
                b2 = spread[c["id"] + "/" + o].astype(np.float64)
                ds = np.abs(b2 - b)
                ds[np.isnan(b) & np.isnan(b2)] = 0.0
                w["spread"] = max(w["spread"], float(np.max(np.where(np.isnan(ds), np.inf, ds))))
            if b.ndim == 1:
                b, a = b[:, None], a[:, None]
            nan_b, nan_a = np.isnan(b), np.isnan(a)
            d = np.where(nan_a & nan_b, 0.0, np.abs(a - b))
            d = np.where(nan_a ^ nan_b, np.inf, d)
            i, j = np.unravel_index(np.argmax(d), d.shape)
            t = tolerance(c, cpts, b, args.tol)
            relaxed = t > args.tol
            over = (d > args.tol).any(axis=1)
            w["ulp_limited"] += int((over & relaxed).sum())
            dr = d[~relaxed]
            if dr.size:
                w["max_in_range"] = max(w["max_in_range"], float(dr.max()))
            bad = int((d > t[:, None]).any(axis=1).sum())
            if bad:
                i, j = np.unravel_index(np.argmax(d / t[:, None]), d.shape)
                failures += 1
                print("FAIL %s.%s: %d of %d points beyond the tolerance (%g or the ulp rule), "
                      "worst %.3g (allowed %.3g) at point %s "
                      "(ours %r, Blender %r, component %d)" % (
                          c["id"], o, bad, len(cpts), args.tol, d[i, j], t[i], cpts[i].tolist(),
                          a[i].tolist(), b[i].tolist(), j))
                i, j = np.unravel_index(np.argmax(d), d.shape)
            if d[i, j] > w["max"] or w["where"] == "-":
                w["max"] = float(d[i, j])
                w["where"] = "%s.%s at %s" % (c["id"], o,
                                             "(%s)" % ", ".join("%.6g" % v for v in cpts[i]))

    lines = ["| node | cases | evaluations | max abs diff where float32 resolves 1e-4 | "
             "max abs diff, all points | points beyond 1e-4 (float32-limited) | "
             "Blender SSE4.1 vs default kernel | worst at |",
             "|---|---:|---:|---:|---:|---:|---:|---|"]
    for node, w in worst.items():
        lines.append("| %s | %d | %d | %.2e | %.2e | %d | %s | %s |" % (
            node, w["cases"], w["points"], w["max_in_range"], w["max"], w["ulp_limited"],
            "%.2e" % w["spread"] if spread is not None else "-", w["where"]))
    print("\n".join(lines))
    if args.table:
        with open(args.table, "w") as f:
            f.write("\n".join(lines) + "\n")
    if failures:
        try:
            with open("/proc/cpuinfo") as f:
                flags = set(f.read().split())
        except OSError:
            flags = set()
        if flags and not {"avx2", "fma"} <= flags:
            print("note: this CPU has no AVX2/FMA, so Blender ran its SSE4.1 kernel, whose "
                  "rounding differs from the AVX2 kernel's that tex_procedural.c follows; Wave "
                  "with strong distortion differs between the two by more than 1e-4 "
                  "(docs/shader-nodes.md, Agreement)")
        raise SystemExit("%d case outputs exceed %g" % (failures, args.tol))
    print("tex_nodes: all %d cases agree with Blender within %g (or the float32 rule)" % (len(cases), args.tol))


if __name__ == "__main__":
    main()
