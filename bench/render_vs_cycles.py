#!/usr/bin/python3
"""render_vs_cycles.py - seconds per image and time to equal error, synthpipe
against Blender/Cycles (CPU), on the Cycles agreement scenes tests/cycles/*.xml.
A benchmark: it prints figures (from one run, on this machine) and exits 0; it
is not a test.

    /usr/bin/python3 bench/render_vs_cycles.py [--build DIR] [--quick]
        [--synthpipe PATH] [--prim-dump PATH] [--blender PATH] [--db DIR]
        [--work DIR] [--threads N] [--scene FILE]... [--all] [--no-convergence]

--build DIR gives both programs: DIR/synthpipe and DIR/tests/prim_dump
(default: build/ of the repository).  The Blender side is
bench/cycles/scene_to_blender.py (the same scene built in Blender 3.4, Cycles
CPU, no adaptive sampling, no denoising, box filter, no clamping).  The
scenes are diffuse_env, metal_env, glass_env and texture_sun of tests/cycles/
(diffuse objects under an environment map, rough metal, glass, textured
surfaces under a sun); --all takes every tests/cycles/*.xml, --scene any.

1. Seconds per image.  Each scenario is sampled with `synthpipe sample` and
   its <image> set to WxH (640x480; --quick 320x240).  At SPP (64) samples
   per pixel and --threads threads (default: all cores) it is rendered by

     synthpipe   `synthpipe render --spp SPP`: the wall clock of the process,
                 nothing subtracted.  Also its own summary ("rendered ... in
                 X s": inside the process, loading included) and an "empty"
                 render (the same scene at 8x6 pixels, 1 spp: process start,
                 database, scene, environment map, BVH, outputs) to show the
                 fixed cost.
     Cycles      blender -b ... -P scene_to_blender.py --spp SPP --threads N.
                 Its render time is Blender's own "Time: MM:SS.ss (Saving:
                 ...)" line minus the saving: scene sync (BVH, lights,
                 importance map, kernels) and sampling, without Blender's
                 start and without building the scene in Python.  Also the
                 sampling alone (the progress lines: "Finished" minus "Sample
                 0/N"), the wall clock of the process, and an empty Blender
                 start (--python-expr "import bpy").

   The ratio of the table is Cycles' render time / synthpipe's wall clock
   (>1: synthpipe is faster), which counts synthpipe's start-up and Cycles'
   not; the sampling-only ratio (Cycles' sampling / synthpipe's wall clock
   minus its empty render) is printed beside it.

2. Time to equal error (skipped with --no-convergence).  At a smaller size
   (128x96; --quick 64x48), each renderer renders a reference of its own at
   REF spp (1024; --quick 256) with another seed (Cycles: --seed 1;
   synthpipe: the scene's index attribute, which seeds its pixel sampler,
   set to 1000), then the scene at 4, 8, 16, 32, 64, 128 spp (--quick 4, 16,
   64).  Each is compared with the renderer's OWN reference, so that only
   noise is measured, not the bias between the renderers (printed apart: the
   relative mean absolute difference of the two references).  The RMSE over
   pixels and RGB channels is corrected for the reference's own noise,
   RMSE^2 * REF / (REF + spp), which holds for independent Monte Carlo noise
   decaying as 1/spp, and divided by the mean of the reference (relative
   RMSE, so that a difference of brightness between the renderers does not
   count as noise).  The target is the relative RMSE Cycles gets at 64 spp; each
   renderer's spp to reach it is interpolated in log-log between the sweep's
   points (extrapolated with the nearest segment's slope when not bracketed:
   marked '~'), and its time at that spp from a least-squares line
   t = a + b * spp through the sweep's times.  Two times: the per-image
   render time as in 1 (synthpipe: its summary; Cycles: "Time:") and the
   sampling alone (synthpipe: summary minus the empty render's summary;
   Cycles: the progress lines).  Printed: spp and seconds to the target for
   each, and their ratio Cycles / synthpipe.

The whole run takes about 6 minutes on an idle 2-core machine, up to about 12
on a busy one (--quick: about 2; --all: about twice as long).
Scratch files go to --work (default /tmp/render_vs_cycles).
"""

import argparse
import glob
import math
import os
import re
import shutil
import struct
import subprocess
import sys
import time
import zlib

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
BLENDER_SCRIPT = os.path.join(HERE, "cycles", "scene_to_blender.py")
# The default scenes: diffuse objects under an environment map, rough metal,
# glass, textured surfaces under a sun (--all: every tests/cycles/*.xml).
FOUR = ("diffuse_env", "metal_env", "glass_env", "texture_sun")


class ToolError(Exception):
    pass


def log(msg):
    sys.stderr.write("[%s] %s\n" % (time.strftime("%H:%M:%S"), msg))
    sys.stderr.flush()


def loadavg():
    """The 1-minute load average (other work on the machine skews the figures)."""
    try:
        return open("/proc/loadavg").read().split()[0]
    except OSError:
        return "n/a"


def run(cmd, what, logfile=None):
    """Run a command; (wall seconds, combined output)."""
    t0 = time.perf_counter()
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    dt = time.perf_counter() - t0
    if logfile:
        with open(logfile, "w") as f:
            f.write(" ".join(cmd) + "\n\n" + r.stdout)
    if r.returncode != 0:
        tail = "\n".join(r.stdout.strip().splitlines()[-15:])
        raise ToolError("%s failed (exit status %d): %s\n%s" % (what, r.returncode, " ".join(cmd),
                                                                 tail))
    return dt, r.stdout


# --- OpenEXR (scanline; no, ZIPS or ZIP compression; half, float or uint) ------------


def read_exr_rgb(path):
    """The beauty's R, G, B channels of a single-part scanline OpenEXR file, float64
    (H, W, 3): ViewLayer.Combined.R/G/B (synthpipe) or R/G/B (Cycles)."""
    data = open(path, "rb").read()
    magic, version = struct.unpack_from("<ii", data, 0)
    if magic != 20000630:
        raise ToolError("%s: not an OpenEXR file" % path)
    if version & (0x200 | 0x800 | 0x1000):
        raise ToolError("%s: tiled, deep or multi-part OpenEXR files are not supported" % path)
    pos, header = 8, {}
    while data[pos] != 0:
        end = data.index(b"\0", pos)
        name = data[pos:end].decode()
        end2 = data.index(b"\0", end + 1)
        (size,) = struct.unpack_from("<i", data, end2 + 1)
        header[name] = data[end2 + 5:end2 + 5 + size]
        pos = end2 + 5 + size
    pos += 1
    chans, raw, p = [], header["channels"], 0
    while raw[p] != 0:
        end = raw.index(b"\0", p)
        (ptype,) = struct.unpack_from("<i", raw, end + 1)
        chans.append((raw[p:end].decode(), ptype))
        p = end + 17
    comp = header["compression"][0]
    xmin, ymin, xmax, ymax = struct.unpack("<iiii", header["dataWindow"])
    w, h = xmax - xmin + 1, ymax - ymin + 1
    lines = {0: 1, 2: 1, 3: 16}.get(comp)
    if lines is None:
        raise ToolError("%s: OpenEXR compression %d is not supported" % (path, comp))
    size_of, dtype_of = {0: 4, 1: 2, 2: 4}, {0: "<u4", 1: "<f2", 2: "<f4"}
    line_bytes = w * sum(size_of[t] for _, t in chans)
    out = {name: np.zeros((h, w)) for name, _ in chans}
    nchunks = (h + lines - 1) // lines
    for off in struct.unpack_from("<%dQ" % nchunks, data, pos):
        y, n = struct.unpack_from("<ii", data, off)
        block = data[off + 8:off + 8 + n]
        nl = min(lines, ymax + 1 - y)
        if comp != 0 and n < nl * line_bytes:
            t = np.frombuffer(zlib.decompress(block), np.uint8).astype(np.int64)
            t[1:] -= 128
            t = (np.cumsum(t) & 0xFF).astype(np.uint8)     # the predictor
            half = (t.size + 1) // 2
            buf = np.empty(t.size, np.uint8)                # the interleaving
            buf[0::2], buf[1::2] = t[:half], t[half:]
            block = buf.tobytes()
        q = 0
        for line in range(nl):
            for name, ptype in chans:
                k = w * size_of[ptype]
                out[name][y - ymin + line] = np.frombuffer(block[q:q + k], dtype_of[ptype])
                q += k
    # synthpipe's multilayer beauty (docs/format-outputs.md), else Cycles' R G B
    prefix = "ViewLayer.Combined." if "ViewLayer.Combined.R" in out else ""
    for c in "RGB":
        if prefix + c not in out:
            raise ToolError("%s: no channel %s" % (path, prefix + c))
    return np.stack([out[prefix + c] for c in "RGB"], axis=-1)


# --- scenes -----------------------------------------------------------------------------


def sample_base(a, scenario, work):
    sdir = os.path.join(work, "sampled")
    shutil.rmtree(sdir, ignore_errors=True)
    run([a.synthpipe, "sample", scenario, "--db", a.db, "--out", sdir, "--quiet"],
        "synthpipe sample")
    path = os.path.join(sdir, "scene_00000000.xml")
    if not os.path.isfile(path):
        raise ToolError("synthpipe sample wrote no %s" % path)
    return open(path, encoding="utf-8").read()


def scene_variant(text, work, tag, width, height, index=None):
    """The sampled scene with another <image> size (and scene index): a file."""
    text, n = re.subn(r'<image width="\d+" height="\d+"',
                      '<image width="%d" height="%d"' % (width, height), text, count=1)
    if n != 1:
        raise ToolError("the sampled scene has no <image width height>")
    if index is not None:
        text, n = re.subn(r'(<scene [^>]*\bindex=")\d+(")', r"\g<1>%d\g<2>" % index, text,
                          count=1)
        if n != 1:
            raise ToolError("the sampled scene has no index attribute")
    d = os.path.join(work, "scenes")
    os.makedirs(d, exist_ok=True)
    path = os.path.join(d, "%s.xml" % tag)
    with open(path, "w", encoding="utf-8") as f:
        f.write(text)
    return path


# --- the renderers --------------------------------------------------------------------

SP_SUMMARY = re.compile(r"rendered \d+ scenes? into .* in ([0-9.]+) s")


def render_synthpipe(a, scene, work, tag, spp):
    out = os.path.join(work, "sp-" + tag)
    shutil.rmtree(out, ignore_errors=True)
    cmd = [a.synthpipe, "render", scene, "--db", a.db, "--out", out, "--spp", str(spp),
           "--threads", str(a.threads)]
    wall, text = run(cmd, "synthpipe render", os.path.join(work, "sp-%s.log" % tag))
    m = SP_SUMMARY.search(text)
    if not m:
        raise ToolError("synthpipe render printed no summary line")
    exrs = glob.glob(os.path.join(out, "scene_*.exr"))
    if len(exrs) != 1:
        raise ToolError("synthpipe render wrote %d EXR files into %s" % (len(exrs), out))
    return {"wall": wall, "inproc": float(m.group(1)), "exr": exrs[0]}


def seconds(tc):
    """Blender's time code: [HH:]MM:SS.ss -> seconds."""
    s = 0.0
    for part in tc.split(":"):
        s = 60 * s + float(part)
    return s


CY_TIME = re.compile(r"^\s*Time: ([0-9:.]+) \(Saving: ([0-9:.]+)\)", re.M)
CY_SAMPLE0 = re.compile(r"\| Time:([0-9:.]+) \|.*\| Sample 0/\d+", re.M)
CY_FINISHED = re.compile(r"\| Time:([0-9:.]+) \|.*\| Finished", re.M)


def render_cycles(a, scene, work, tag, spp, seed=0):
    exr = os.path.join(work, "cy-%s.exr" % tag)
    if os.path.exists(exr):
        os.remove(exr)
    cmd = [a.blender, "-b", "--factory-startup", "--python-exit-code", "1", "-P", BLENDER_SCRIPT,
           "--", "--scene", scene, "--db", a.db, "--out", exr, "--spp", str(spp), "--seed",
           str(seed), "--threads", str(a.threads), "--prim-dump", a.prim_dump]
    wall, text = run(cmd, "blender (scene_to_blender.py)", os.path.join(work, "cy-%s.log" % tag))
    if not os.path.isfile(exr):
        raise ToolError("blender wrote no %s" % exr)
    r = {"wall": wall, "exr": exr}
    m = CY_TIME.search(text)
    if not m:
        raise ToolError("blender printed no 'Time: ... (Saving: ...)' line (see %s)" %
                        os.path.join(work, "cy-%s.log" % tag))
    r["render"] = seconds(m.group(1)) - seconds(m.group(2))
    s0, fin = CY_SAMPLE0.findall(text), CY_FINISHED.findall(text)
    r["sync"] = seconds(s0[-1]) if s0 else float("nan")
    r["sampling"] = seconds(fin[-1]) - seconds(s0[-1]) if s0 and fin else float("nan")
    return r


# --- error and interpolation --------------------------------------------------------


def rel_rmse(img, ref, spp, ref_spp):
    """RMSE against the reference, corrected for the reference's noise, / the reference's mean."""
    mse = float(np.mean((img - ref) ** 2))
    return math.sqrt(mse * ref_spp / (ref_spp + spp)) / float(ref.mean())


def spp_for(points, target):
    """points: [(spp, rmse)] by spp.  spp where rmse = target (log-log); (spp, extrapolated)."""
    ls = [math.log(s) for s, _ in points]
    lr = [math.log(max(r, 1e-30)) for _, r in points]
    lt = math.log(target)

    def along(i, j):
        slope = (lr[j] - lr[i]) / (ls[j] - ls[i]) if ls[j] != ls[i] else 0.0
        if slope >= -1e-6:
            slope = -0.5
        return math.exp(ls[i] + (lt - lr[i]) / slope)

    for i in range(1, len(points)):
        if (lr[i - 1] - lt) * (lr[i] - lt) <= 0 and lr[i - 1] != lr[i]:
            return along(i - 1, i), False
    if lt > lr[0]:          # reached before the first point
        return along(0, 1), True
    return along(len(points) - 2, len(points) - 1), True


def time_at(points, spp):
    """Least-squares line through [(spp, seconds)], evaluated at spp."""
    x = np.array([p[0] for p in points], float)
    y = np.array([p[1] for p in points], float)
    b, c = np.polyfit(x, y, 1)
    return float(c + b * spp)


# --- the benchmark -------------------------------------------------------------------


def fmt(x, nd=2):
    return "n/a" if x is None or (isinstance(x, float) and math.isnan(x)) else "%.*f" % (nd, x)


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--build", default=os.path.join(REPO, "build"),
                   help="build folder with synthpipe and tests/prim_dump (default build/)")
    p.add_argument("--synthpipe", help="the synthpipe program (default BUILD/synthpipe)")
    p.add_argument("--prim-dump", help="the prim_dump program (default BUILD/tests/prim_dump)")
    p.add_argument("--blender", default="blender")
    p.add_argument("--db", default=os.path.join(REPO, "materials_db"))
    p.add_argument("--work", default="/tmp/render_vs_cycles", help="scratch folder")
    p.add_argument("--threads", type=int, default=os.cpu_count() or 1,
                   help="threads of both renderers (default: all cores)")
    p.add_argument("--scene", action="append",
                   help="a scenario; repeatable (default: the four scenes %s of tests/cycles/)"
                   % ", ".join(FOUR))
    p.add_argument("--all", action="store_true", help="every scenario of tests/cycles/")
    p.add_argument("--quick", action="store_true", help="smaller sizes and fewer spp steps")
    p.add_argument("--no-convergence", action="store_true",
                   help="seconds per image only, no time-to-error part")
    a = p.parse_args()
    a.synthpipe = a.synthpipe or os.path.join(a.build, "synthpipe")
    a.prim_dump = a.prim_dump or os.path.join(a.build, "tests", "prim_dump")
    for tool in ("synthpipe", "prim_dump", "blender"):
        if not shutil.which(getattr(a, tool)):
            p.error("--%s %s: not an executable program" % (tool.replace("_", "-"),
                                                           getattr(a, tool)))
    if not os.path.isfile(BLENDER_SCRIPT):
        p.error("%s is missing" % BLENDER_SCRIPT)
    if a.scene:
        scenes = a.scene
    else:
        every = sorted(glob.glob(os.path.join(REPO, "tests", "cycles", "*.xml")))
        four = [s for s in every if os.path.splitext(os.path.basename(s))[0] in FOUR]
        scenes = every if a.all or not four else four
    if not scenes:
        p.error("no scenarios (tests/cycles/*.xml is empty)")
    if a.quick:
        W, H, SPP = 320, 240, 64
        CW, CH, REF, SWEEP = 64, 48, 256, [4, 16, 64]
    else:
        W, H, SPP = 640, 480, 64
        CW, CH, REF, SWEEP = 128, 96, 1024, [4, 8, 16, 32, 64, 128]
    TARGET_SPP = 64
    os.makedirs(a.work, exist_ok=True)

    t_start = time.perf_counter()
    print("render_vs_cycles: %s, %d cores, %d threads per renderer, load average %s" %
          (time.strftime("%Y-%m-%d %H:%M"), os.cpu_count() or 0, a.threads, loadavg()),
          flush=True)
    try:
        if float(loadavg()) > 0.5:
            print("note: the machine is not idle (load average %s): other work skews the times"
                  % loadavg(), flush=True)
    except ValueError:
        pass
    _, v = run([a.synthpipe, "--version"], "synthpipe --version")
    _, bv = run([a.blender, "--version"], "blender --version")
    print("%s; %s" % (v.strip(), bv.strip().splitlines()[0]), flush=True)

    try:
        log("empty Blender start")
        t_blender_empty = min(run([a.blender, "-b", "--factory-startup", "--python-exit-code", "1",
                                   "--python-expr", "import bpy"], "blender (empty)")[0]
                              for _ in range(2))
        rows, conv = [], []
        for scenario in scenes:
            name = os.path.splitext(os.path.basename(scenario))[0]
            work = os.path.join(a.work, name)
            shutil.rmtree(work, ignore_errors=True)
            os.makedirs(work)
            base = sample_base(a, scenario, work)
            # 1. seconds per image
            tiny = scene_variant(base, work, "empty", 8, 6)
            log("%s: empty renders" % name)
            sp_e = render_synthpipe(a, tiny, work, "empty", 1)
            cy_e = render_cycles(a, tiny, work, "empty", 1)
            main_scene = scene_variant(base, work, "main", W, H)
            log("%s: synthpipe %dx%d %d spp" % (name, W, H, SPP))
            sp = render_synthpipe(a, main_scene, work, "main", SPP)
            log("%s: Cycles %dx%d %d spp" % (name, W, H, SPP))
            cy = render_cycles(a, main_scene, work, "main", SPP)
            sp_img, cy_img = read_exr_rgb(sp["exr"]), read_exr_rgb(cy["exr"])
            rows.append(dict(name=name, sp=sp, cy=cy, sp_e=sp_e, cy_e=cy_e,
                             mean_ratio=float(sp_img.mean() / cy_img.mean())))
            log("%s: synthpipe %.2f s (wall), Cycles %.2f s (Time:), ratio %.2f; load average %s"
                % (name, sp["wall"], cy["render"], cy["render"] / sp["wall"], loadavg()))
            if a.no_convergence:
                continue
            # 2. time to equal error
            cscene = scene_variant(base, work, "conv", CW, CH)
            cref = scene_variant(base, work, "conv-ref", CW, CH, index=1000)
            cempty = scene_variant(base, work, "conv-empty", 8, 6)
            log("%s: references %dx%d %d spp" % (name, CW, CH, REF))
            sp_ref = read_exr_rgb(render_synthpipe(a, cref, work, "ref", REF)["exr"])
            cy_ref = read_exr_rgb(render_cycles(a, cscene, work, "ref", REF, seed=1)["exr"])
            sp_ce = render_synthpipe(a, cempty, work, "conv-empty", 1)
            c = dict(name=name, sp=[], cy=[], sp_empty=sp_ce["inproc"],
                     refdiff=float(np.abs(sp_ref - cy_ref).mean() / cy_ref.mean()),
                     ref_mean=float(sp_ref.mean()), cy_ref_mean=float(cy_ref.mean()))
            for s in SWEEP:
                log("%s: sweep %d spp" % (name, s))
                r = render_synthpipe(a, cscene, work, "s%d" % s, s)
                c["sp"].append((s, rel_rmse(read_exr_rgb(r["exr"]), sp_ref, s, REF), r["inproc"],
                                r["inproc"] - sp_ce["inproc"]))
                r = render_cycles(a, cscene, work, "s%d" % s, s)
                c["cy"].append((s, rel_rmse(read_exr_rgb(r["exr"]), cy_ref, s, REF), r["render"],
                                r["sampling"]))
            conv.append(c)
    except ToolError as e:
        print("render_vs_cycles: error: %s" % e, file=sys.stderr)
        return 1

    # --- tables ---
    print("\n== seconds per image: %dx%d, %d spp, %d threads (ratio = Cycles / synthpipe; >1: "
          "synthpipe faster)" % (W, H, SPP, a.threads))
    print("%-12s %14s %14s %8s   %16s %8s   %9s" % ("scene", "synthpipe s", "Cycles s", "ratio",
                                                 "sampling-only", "ratio", "mean sp/cy"))
    print("%-12s %14s %14s %8s   %8s %7s %8s   %9s" % ("", "(wall clock)", "(\"Time:\")", "",
                                                     "sp", "cy", "", ""))
    for r in rows:
        sp_samp = r["sp"]["wall"] - r["sp_e"]["wall"]
        print("%-12s %14.2f %14.2f %8.2f   %8.2f %7.2f %8.2f   %9.4f" % (
            r["name"], r["sp"]["wall"], r["cy"]["render"], r["cy"]["render"] / r["sp"]["wall"],
            sp_samp, r["cy"]["sampling"], r["cy"]["sampling"] / sp_samp, r["mean_ratio"]))
    print("sampling-only: synthpipe = wall clock minus its empty render; Cycles = progress lines "
          "'Finished' minus 'Sample 0/N'")
    print("\nbreakdown (seconds):")
    print("%-12s | %9s %9s %9s | %9s %9s %9s %9s %9s" % (
        "scene", "sp empty", "sp inproc", "sp wall", "cy empty", "cy sync", "cy sampl",
        "cy Time:", "cy wall"))
    for r in rows:
        print("%-12s | %9.2f %9.2f %9.2f | %9.2f %9.2f %9.2f %9.2f %9.2f" % (
            r["name"], r["sp_e"]["wall"], r["sp"]["inproc"], r["sp"]["wall"], r["cy_e"]["wall"],
            r["cy"]["sync"], r["cy"]["sampling"], r["cy"]["render"], r["cy"]["wall"]))
    print("sp empty / cy empty: wall clock of the same scene at 8x6, 1 spp; empty Blender start "
          "(--python-expr 'import bpy'): %.2f s" % t_blender_empty)
    print("sp inproc: synthpipe's own summary (loading, rendering, writing); cy sync: Cycles' "
          "clock at 'Sample 0'; cy Time: Blender's 'Time:' minus saving")
    if rows:
        gm = math.exp(sum(math.log(r["cy"]["render"] / r["sp"]["wall"]) for r in rows) / len(rows))
        print("geometric mean of the ratio: %.2f" % gm)

    if conv:
        print("\n== time to equal error: %dx%d, each renderer against its own %d-spp reference "
              "(another seed), sweep %s spp" % (CW, CH, REF, " ".join(map(str, SWEEP))))
        print("relative RMSE = RMSE over pixels and RGB, corrected for the reference's noise "
              "(x sqrt(REF/(REF+spp))), / the reference's mean; target = Cycles' at %d spp" %
              TARGET_SPP)
        for c in conv:
            print("\n%s (reference means: synthpipe %.4f, Cycles %.4f; rel. mean abs diff of the "
                  "two references %.2f%%)" % (c["name"], c["ref_mean"], c["cy_ref_mean"],
                                              100 * c["refdiff"]))
            print("  %6s | %10s %9s %9s | %10s %9s %9s" % ("spp", "sp rRMSE", "sp s", "sp sampl",
                                                          "cy rRMSE", "cy s", "cy sampl"))
            for (s, e1, t1, u1), (_, e2, t2, u2) in zip(c["sp"], c["cy"]):
                print("  %6d | %9.2f%% %9.2f %9.2f | %9.2f%% %9.2f %9.2f" % (
                    s, 100 * e1, t1, u1, 100 * e2, t2, u2))
        print("\n%-12s %9s | %8s %9s %9s | %8s %9s %9s | %8s %8s" % (
            "scene", "target", "sp spp", "sp s", "sp sampl", "cy spp", "cy s", "cy sampl",
            "ratio", "sampl"))
        ratios = []
        for c in conv:
            target = dict((s, e) for s, e, _, _ in c["cy"]).get(TARGET_SPP)
            if target is None:
                continue
            res = {}
            for who in ("sp", "cy"):
                pts = c[who]
                spp_x, extra = spp_for([(s, e) for s, e, _, _ in pts], target)
                t = time_at([(s, t) for s, _, t, _ in pts], spp_x)
                u = time_at([(s, u) for s, _, _, u in pts], spp_x)
                res[who] = (spp_x, extra, t, u)
            sp_, cy_ = res["sp"], res["cy"]
            ratio, ratio_s = cy_[2] / sp_[2], cy_[3] / sp_[3] if sp_[3] > 0 else float("nan")
            ratios.append((ratio, ratio_s))
            print("%-12s %8.2f%% | %7s%1s %9.2f %9.2f | %7s%1s %9.2f %9.2f | %8.2f %8s" % (
                c["name"], 100 * target, "%.1f" % sp_[0], "~" if sp_[1] else "", sp_[2], sp_[3],
                "%.1f" % cy_[0], "~" if cy_[1] else "", cy_[2], cy_[3], ratio, fmt(ratio_s)))
        print("spp: to reach the target ('~': extrapolated); s: per-image render time (synthpipe's "
              "summary, Cycles' 'Time:'), sampl: sampling alone, both from a line fitted to the "
              "sweep; ratio = Cycles / synthpipe (>1: synthpipe faster)")
        if ratios:
            gm = math.exp(sum(math.log(r) for r, _ in ratios) / len(ratios))
            good = [s for _, s in ratios if s > 0 and not math.isnan(s)]
            gms = math.exp(sum(math.log(s) for s in good) / len(good)) if good else float("nan")
            print("geometric mean of the ratio: %.2f (per-image time), %s (sampling alone)" %
                  (gm, fmt(gms)))
    print("\ntotal %.0f s; load average at the end %s" % (time.perf_counter() - t_start, loadavg()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
