#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Geometry Pointiness and Random Per Island against Blender 3.4 / Cycles.

    tests/topology.py --blender blender --eval build/tests/topology_eval --work DIR [--tol 1e-4]

1. tests/blender/topology_oracle.py builds the test meshes (Suzanne: three islands; a bumpy
   icosphere; two cubes and a bent grid in one mesh; Suzanne flat-shaded and a smooth UV
   sphere exported by the add-on, split at seams and sharp edges), writes their .spm and has
   Cycles bake (Pointiness, Random Per Island) at every triangle corner;
2. topology_eval computes both from each .spm as the renderer does (sp__mesh_topology);
3. fails unless the pointiness agrees within --tol at every corner, and Random Per Island is
   equal (within 1e-6) for the meshes built from the .spm, or splits the triangles into the
   same islands (one value per island, distinct between islands) for the exported ones.

Run by ctest as topology_blender (label blender; tests/topology.cmake).
"""

import argparse
import json
import os
import subprocess
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ORACLE = os.path.join(HERE, "blender", "topology_oracle.py")


def partition(values):
    """Triangle islands as labels 0, 1, ... in order of first appearance."""
    labels, seen = [], {}
    for v in values:
        labels.append(seen.setdefault(v, len(seen)))
    return np.array(labels)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--blender", default="blender")
    ap.add_argument("--eval", required=True)
    ap.add_argument("--work", required=True)
    ap.add_argument("--tol", type=float, default=1e-4)
    a = ap.parse_args()
    os.makedirs(a.work, exist_ok=True)
    r = subprocess.run([a.blender, "-b", "--factory-startup", "--python-exit-code", "1", "-P",
                        ORACLE, "--", "--work", a.work], stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT, text=True)
    if r.returncode != 0:
        print(r.stdout[-4000:])
        print("topology: the Blender oracle failed (exit %d)" % r.returncode)
        return 1
    with open(os.path.join(a.work, "oracle.json")) as f:
        oracle = json.load(f)
    failed = 0
    for c in oracle["cases"]:
        out = os.path.join(a.work, c["name"] + ".ours.txt")
        e = subprocess.run([a.eval, c["spm"], out], stderr=subprocess.PIPE, text=True)
        if e.returncode != 0:
            print("%s: topology_eval failed: %s" % (c["name"], e.stderr.strip()))
            failed += 1
            continue
        ours = np.loadtxt(out, ndmin=2)
        bp = np.array(c["pointiness"])
        br = np.array(c["random"])
        if ours.shape[0] != bp.size:
            print("%s: %d corners here, %d in Blender" % (c["name"], ours.shape[0], bp.size))
            failed += 1
            continue
        dp = np.abs(ours[:, 0] - bp)
        worst = int(np.argmax(dp))
        ok_p = dp.max() <= a.tol
        tri_ours = ours[::3, 1]
        tri_bl = br[::3]
        spread = max(np.ptp(ours[:, 1].reshape(-1, 3), axis=1).max(),
                     np.ptp(br.reshape(-1, 3), axis=1).max())
        if c["kind"] == "harness":
            dr = np.abs(tri_ours - tri_bl).max()
            ok_r = dr <= 1e-6 and spread <= 1e-6
            rtext = "random per island max |diff| %.2g" % dr
        else:
            po, pb = partition(tri_ours.tolist()), partition(tri_bl.tolist())
            ok_r = bool(np.array_equal(po, pb)) and spread <= 1e-6
            rtext = "islands: %d here, %d in Blender%s" % (po.max() + 1, pb.max() + 1,
                                                           "" if ok_r else " (DIFFER)")
        n_islands = len(set(tri_bl.tolist()))
        print("%-16s %-7s %5d tris %2d islands  pointiness max |diff| %.2e (corner %d: %.6f "
              "vs Blender %.6f, range %.3f..%.3f)  %s  %s" % (
                  c["name"], c["kind"], c["triangles"], n_islands, dp.max(), worst,
                  ours[worst, 0], bp[worst], bp.min(), bp.max(), rtext,
                  "ok" if ok_p and ok_r else "FAIL"))
        if not (ok_p and ok_r):
            failed += 1
    print("topology: %d of %d meshes agree with Blender %s" % (
        len(oracle["cases"]) - failed, len(oracle["cases"]), oracle["blender"]))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
