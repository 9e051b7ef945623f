#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""The add-on's render preview through the native module: a 3x3 contact
sheet of 256x256 tiles at 16 spp (bench/README.md).

    PYTHONPATH=build/python /usr/bin/python3 bench/bench_python_preview.py [--db DIR]
        [--scenario FILE] [--tile N] [--spp N] [--repeat N]

Nine samples (0..8) of the scenario (default: scenarios/default.xml, the
bundled database) are resolved by the sampler, rendered by the batch
renderer at tile x tile pixels and spp samples per pixel, and composed into
one float32 RGBA sheet with labels (``_synthpipe.draw_text``), as
addon/native_preview.py does.  Two ways are timed:

  direct       every tile straight to spp (Renderer.render, step=spp)
  progressive  every tile at 1, 4, 16, ... spp in turn, the sheet refreshed
               after each tile (the add-on's refinement)

Printed: seconds per sheet (best of --repeat, after one warm-up that loads
meshes and environment maps into the cache), with the goal of 2 s, the CPU
seconds of the process (on a shared machine the wall time also counts what
others take) and paths per second.  A
benchmark, not a test: nothing passes or fails.
"""

import argparse
import os
import sys
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--db", default=os.path.join(ROOT, "materials_db"))
    ap.add_argument("--scenario", default=os.path.join(ROOT, "scenarios", "default.xml"))
    ap.add_argument("--tile", type=int, default=256)
    ap.add_argument("--spp", type=int, default=16)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    import _synthpipe as sp

    db = sp.Database(args.db)
    sampler = sp.Sampler(sp.Scenario(args.scenario), db)
    renderer = sp.Renderer(db)
    n, tile, spp = 9, args.tile, args.spp
    scenes = [sampler.scene(i) for i in range(n)]
    label_h = 2 * sp.FONT_HEIGHT + 6
    w, h = 3 * tile, 3 * (tile + label_h)

    def sheet_of():
        s = np.zeros((h, w, 4), np.float32)
        s[:, :, 3] = 1
        for k, sc in enumerate(scenes):
            x, y = (k % 3) * tile, (k // 3) * (tile + label_h) + tile
            o = sc["objects"][0]
            sp.draw_text(s, w, h, x + 3, y + 3, "#%d %s\n%s" % (
                sc["index"], o["model"], " ".join(o["materials"].values())[:40]), flip=True)
        return s

    def put(s, k, frame):
        px = np.frombuffer(frame.pixels(flip=True), np.float32).reshape(tile, tile, 4)
        x, y = (k % 3) * tile, (k // 3) * (tile + label_h)
        s[h - y - tile:h - y, x:x + tile, :3] = px[:, :, :3]

    def direct():
        s = sheet_of()
        for k, sc in enumerate(scenes):
            put(s, k, renderer.render(sc, width=tile, height=tile, spp=spp, step=spp))
        return s

    def progressive():
        s = sheet_of()
        frames = [renderer.load(sc, width=tile, height=tile, spp=spp) for sc in scenes]
        levels, m = [], 1
        while m < spp:
            levels.append(m)
            m *= 4
        levels.append(spp)
        for lv in levels:
            for k, f in enumerate(frames):
                f.render(lv - f.samples, step=lv - f.samples)
                put(s, k, f)
        for f in frames:
            f.close()
        return s

    print("native preview: 3x3 sheet of %dx%d tiles at %d spp (%s), %s, %d cores"
          % (tile, tile, spp, os.path.basename(args.scenario), os.path.basename(sp.__file__),
             os.cpu_count()))
    direct()   # warm-up: the cache loads meshes, textures and environment maps
    results = {}
    for name, fn in (("direct", direct), ("progressive", progressive)):
        best = None
        for _ in range(max(1, args.repeat)):
            t0, c0 = time.perf_counter(), time.process_time()
            s = fn()
            dt, cpu = time.perf_counter() - t0, time.process_time() - c0
            if best is None or dt < best[0]:
                best = (dt, cpu)
        results[name] = (best[0], s)
        paths = n * tile * tile * spp
        print("  %-12s %6.3f s per sheet  (goal 2 s: %s); %.2f CPU s, %.2f Mpaths/s, "
              "%.2f Mpaths per CPU s" % (name, best[0], "met" if best[0] < 2 else "not met",
                                        best[1], paths / best[0] / 1e6, paths / best[1] / 1e6))
    same = np.array_equal(results["direct"][1], results["progressive"][1])
    print("  direct and progressive sheets identical: %s" % same)
    return 0


if __name__ == "__main__":
    sys.exit(main())
