#!/usr/bin/env python3
"""The cost of the overscan (docs/post.md#overscan): render time with and without it.

    bench_overscan.py SYNTHPIPE SOURCE_DIR WORK_DIR [--frames N] [--spp N]

Samples the first N frames (default 6) of scenarios/post-ablation.xml twice: the base
scenario (barrel distortion k1 in [-0.4, -0.15], lateral chromatic aberration, ...: the film
is overscanned) and its variant `no-lens` (the same samples through a pinhole: no overscan).
Both are rendered with `synthpipe render --threads 1 --spp N` (default 16); the CPU time of
each render command is measured (getrusage of the child) and printed per frame, with the
rendered pixels of the film (from the per-frame JSON's overscan record) against the picture's.
Prints figures; never a test.
"""
import json
import os
import resource
import shutil
import subprocess
import sys


def cpu_of(args):
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    subprocess.run(args, check=True, capture_output=True)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def main():
    cli, src, work = sys.argv[1], sys.argv[2], sys.argv[3]
    frames, spp = 6, 16
    if "--frames" in sys.argv:
        frames = int(sys.argv[sys.argv.index("--frames") + 1])
    if "--spp" in sys.argv:
        spp = int(sys.argv[sys.argv.index("--spp") + 1])
    db = os.path.join(src, "materials_db")
    scenario = os.path.join(src, "scenarios", "post-ablation.xml")
    if os.path.isdir(work):
        shutil.rmtree(work)
    os.makedirs(work)
    times, pixels = {}, {}
    for variant in ("no-lens", None):
        tag = variant or "lens"
        sdir = os.path.join(work, "scenes-" + tag)
        subprocess.run([cli, "sample", scenario, "--db", db, "--out", sdir,
                        "--range", "0:%d" % frames] + (["--variant", variant] if variant else []),
                       check=True, capture_output=True)
        scenes = sorted(os.path.join(sdir, n) for n in os.listdir(sdir)
                        if n.startswith("scene_") and n.endswith(".xml"))
        rdir = os.path.join(work, "render-" + tag)
        times[tag], pixels[tag] = [], []
        for s in scenes:
            times[tag].append(cpu_of([cli, "render", s, "--db", db, "--out", rdir,
                                      "--threads", "1", "--spp", str(spp), "--quiet"]))
            meta = json.load(open(os.path.join(rdir, os.path.basename(s)[:-4] + ".json")))
            im = meta["image"]
            o = im.get("overscan")
            pixels[tag].append(((o["render_width"] * o["render_height"]) if o else
                                im["width"] * im["height"], im["width"] * im["height"]))
    print("bench_overscan: scenarios/post-ablation.xml, %d frames, %d spp, 1 thread, CPU s "
          "per frame (render command, load and outputs included)" % (frames, spp))
    print("%-6s %-12s %10s %12s %8s %9s" % ("frame", "film", "pixels", "pinhole s", "lens s",
                                             "ratio"))
    for i in range(len(times["lens"])):
        film, pic = pixels["lens"][i]
        print("%-6d %-12s %10.3f %12.2f %8.2f %9.3f"
              % (i, "%.3fx" % (film / pic), film / 1e6, times["no-lens"][i], times["lens"][i],
                 times["lens"][i] / times["no-lens"][i]))
    tl, tp = sum(times["lens"]), sum(times["no-lens"])
    fl = sum(p[0] for p in pixels["lens"]) / sum(p[1] for p in pixels["lens"])
    print("all    %-12s %10s %12.2f %8.2f %9.3f" % ("%.3fx" % fl, "", tp, tl, tl / tp))


if __name__ == "__main__":
    sys.exit(main())
