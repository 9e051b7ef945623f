#!/usr/bin/python3
"""compare.py - the Cycles agreement check (docs/cycles-agreement.md).

    /usr/bin/python3 bench/cycles/compare.py --scene tests/cycles/NAME.xml [--scene ...]
        --db materials_db --synthpipe build/synthpipe --prim-dump build/tests/prim_dump
        [--blender blender] [--oiiotool oiiotool] [--work DIR] [--spp N]
        [--threads N] [--threshold 0.03] [--noise-floor] [--pictures DIR]

For each scenario (one sample, docs/format-scenario.md):

1. `synthpipe sample` it into WORK/NAME/scene, then
2. render the scene with `synthpipe render --spp N` (WORK/NAME/synthpipe) and
   with Blender/Cycles through bench/cycles/scene_to_blender.py at the same
   spp (WORK/NAME/cycles.exr),
3. read both beauty images (linear RGB; EXRs read with oiiotool --dumpdata,
   no OpenImageIO Python module needed; for a scene with a shadow catcher,
   <ground mode="catcher">, both Shadow Catcher passes instead) and report

       rel_mad  = mean over pixels and channels |synthpipe - cycles|
                  / mean over pixels and channels of cycles
       bias     = mean(synthpipe) / mean(cycles) - 1   (also per channel)

   The scene passes when rel_mad <= --threshold (0.03, the issue's
   criterion).  rel_mad includes the Monte Carlo noise of both images;
   --noise-floor also renders Cycles a second time with another seed and
   reports the same number between the two Cycles images, i.e. what noise
   alone gives at this spp.

With --pictures DIR, each scene is rendered again at --picture-size
(default 256x192; the scene's <image> size is changed, nothing else) and DIR
gets cycles-NAME.png: synthpipe | Cycles | 4 x |difference|, sRGB-encoded
(clipped at 1), plus the numbers at that size on stdout.

Exit status: 0 every scene agrees, 1 some scene does not (or a tool failed),
2 bad command line.
"""

import argparse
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
SCRIPT = os.path.join(HERE, "scene_to_blender.py")

# Samples per pixel of each comparison scene, chosen so that the noise of the
# two images together stays well below the 3 % criterion at 96 x 72 and each
# scene takes well under a minute on 2 cores (docs/cycles-agreement.md).
DEFAULT_SPP = {"diffuse_env": 1024, "metal_env": 1024, "glass_env": 2048, "texture_sun": 512,
               "shadow_catcher": 512}


class ToolError(Exception):
    pass


def reusable(a, cmd, log, out):
    """--reuse: the render `out` of an earlier run with the same command
    (the first line of its log) is kept instead of rendering again."""
    if not (a.reuse and log and os.path.exists(out) and os.path.isfile(log)):
        return False
    with open(log, encoding="utf-8", errors="replace") as f:
        return f.readline().rstrip("\n") == " ".join(cmd)


def run(cmd, what, log=None):
    t0 = time.time()
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if log:
        with open(log, "w") as f:
            f.write(" ".join(cmd) + "\n\n" + r.stdout)
    if r.returncode != 0:
        tail = "\n".join(r.stdout.strip().splitlines()[-15:])
        raise ToolError("%s failed (exit status %d): %s\n%s" % (what, r.returncode,
                                                                 " ".join(cmd), tail))
    return time.time() - t0


# --- images ---------------------------------------------------------------------

PIXEL = re.compile(r"^\s*Pixel \((\d+), (\d+)\):(.*)$")
HEADER = re.compile(r":\s*(\d+)\s*x\s*(\d+),\s*(\d+) channel")


def read_rgb(oiiotool, path, work, prefix=""):
    """The R, G, B channels of an EXR as float64 (H, W, 3), via oiiotool.
    prefix: "ViewLayer.Combined." for synthpipe's multilayer EXR
    (docs/format-outputs.md), "" for Cycles' single-layer one."""
    tmp = os.path.join(work, os.path.basename(path) + ".rgb.exr")
    chans = ",".join(prefix + c for c in "RGB")
    run([oiiotool, path, "--ch", chans, "-d", "float", "-o", tmp], "oiiotool --ch " + chans)
    r = subprocess.run([oiiotool, "--dumpdata:empty=1", tmp], stdout=subprocess.PIPE,
                       stderr=subprocess.PIPE, text=True)
    if r.returncode != 0:
        raise ToolError("oiiotool --dumpdata %s failed: %s" % (tmp, r.stderr.strip()))
    lines = r.stdout.splitlines()
    m = HEADER.search(lines[0]) if lines else None
    if not m or int(m.group(3)) != 3:
        raise ToolError("oiiotool --dumpdata %s: unexpected header %r" % (tmp, lines[:1]))
    w, h = int(m.group(1)), int(m.group(2))
    img = np.full((h, w, 3), np.nan)
    for line in lines[1:]:
        p = PIXEL.match(line)
        if p:
            x, y = int(p.group(1)), int(p.group(2))
            img[y, x] = [float(v) for v in p.group(3).split()]
    if np.isnan(img).any():
        raise ToolError("%s: oiiotool --dumpdata did not give every pixel (or gave NaN)" % path)
    os.remove(tmp)
    return img


def metrics(sp, cy):
    if sp.shape != cy.shape:
        raise ToolError("image sizes differ: synthpipe %s, cycles %s" % (sp.shape, cy.shape))
    mean_c = cy.mean()
    if not mean_c > 0:
        raise ToolError("the Cycles image is black: nothing to compare")
    return {
        "rel_mad": float(np.abs(sp - cy).mean() / mean_c),
        "bias": float(sp.mean() / mean_c - 1),
        "bias_rgb": [float(sp[..., k].mean() / cy[..., k].mean() - 1)
                     if cy[..., k].mean() > 0 else 0.0 for k in range(3)],
        "mean_synthpipe": float(sp.mean()),
        "mean_cycles": float(mean_c),
    }


def expected_difference(sa, sb, c0, c1):
    """The noise-free comparison (docs/cycles-agreement.md#the-noise-free-estimate)
    from two independent renders of each side: sa, sb (synthpipe, two seeds)
    and c0, c1 (Cycles, two seeds), arrays (H, W, 3).

    With s, c the expected images, E[(sa - c0)(sb - c1)] = (s - c)^2 at every
    pixel and channel (the four renders independent), and so for the other
    pairing (sa - c1)(sb - c0); the mean m of the two pairings' products
    over pixels and channels is an unbiased estimate of the mean squared difference of the
    expected images, and rel_rms = sqrt(m) / mean(c) their relative RMS
    difference, an upper bound of their relative MAD (MAD <= RMS).  The
    standard errors are those of means over pixels (independent noise from
    pixel to pixel; a pixel's three channels together): m_se the sample
    standard deviation of the per-pixel products over sqrt(pixels); the bias
    of the means of both pairs, with its standard error likewise."""
    if not (sa.shape == sb.shape == c0.shape == c1.shape):
        raise ToolError("image sizes differ")
    mean_c = 0.5 * (c0.mean() + c1.mean())
    if not mean_c > 0:
        raise ToolError("the Cycles images are black: nothing to compare")
    n = sa.shape[0] * sa.shape[1]
    # both pairings, each unbiased, averaged (a U-statistic: less variance)
    p1 = ((sa - c0) * (sb - c1)).reshape(n, -1).mean(axis=1)
    p2 = ((sa - c1) * (sb - c0)).reshape(n, -1).mean(axis=1)
    prod = 0.5 * (p1 + p2)
    m = float(prod.mean())
    m_se = float(prod.std(ddof=1) / np.sqrt(n))
    d = (0.5 * (sa + sb) - 0.5 * (c0 + c1)).reshape(n, -1).mean(axis=1)
    rel = lambda v: float(np.sqrt(max(v, 0.0)) / mean_c)
    return {
        "ms": m, "ms_se": m_se,
        # each pairing alone, with its standard error: their spread shows
        # how much single pixels (fireflies) weigh
        "ms_pairings": [(float(q.mean()), float(q.std(ddof=1) / np.sqrt(n))) for q in (p1, p2)],
        "rel_rms": rel(m),
        # one standard error either side of m, as a relative RMS
        "rel_rms_lo": rel(m - m_se), "rel_rms_hi": rel(m + m_se),
        # m + 2 standard errors: an upper bound at about 97.5 % confidence
        "rel_rms_bound": rel(m + 2 * m_se),
        "bias2": float(d.mean() / mean_c),
        "bias2_se": float(d.std(ddof=1) / np.sqrt(n) / mean_c),
        "mean_c2": float(mean_c),
    }


def srgb8(x):
    x = np.clip(np.nan_to_num(x), 0.0, 1.0)
    y = np.where(x <= 0.0031308, 12.92 * x, 1.055 * np.power(x, 1 / 2.4) - 0.055)
    return (np.clip(y, 0, 1) * 255 + 0.5).astype(np.uint8)


def write_png(path, rgb8):
    """8-bit RGB PNG with the standard library (as scripts/gen_default_textures.py)."""
    h, w, _ = rgb8.shape
    raw = b"".join(b"\0" + rgb8[y].tobytes() for y in range(h))

    def chunk(kind, data):
        body = kind + data
        return struct.pack(">I", len(data)) + body + struct.pack(">I", zlib.crc32(body) & 0xFFFFFFFF)

    png = (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)) +
           chunk(b"sRGB", b"\0") + chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b""))
    tmp = path + ".tmp"
    with open(tmp, "wb") as f:
        f.write(png)
    os.replace(tmp, path)


def side_by_side(sp, cy, path):
    gap = np.ones((sp.shape[0], 4, 3))
    diff = 4 * np.abs(sp - cy)
    write_png(path, srgb8(np.concatenate([sp, gap, cy, gap, diff], axis=1)))


# --- one scene ----------------------------------------------------------------------


def sample_scene(a, scenario, work, size=None):
    sdir = os.path.join(work, "scene")
    shutil.rmtree(sdir, ignore_errors=True)
    run([a.synthpipe, "sample", scenario, "--db", a.db, "--out", sdir, "--quiet"],
        "synthpipe sample")
    scene = os.path.join(sdir, "scene_00000000.xml")
    if not os.path.isfile(scene):
        raise ToolError("synthpipe sample wrote no %s" % scene)
    if size:
        # the same scene at another size: only <image width height> changes
        text = open(scene, encoding="utf-8").read()
        text, n = re.subn(r'<image width="\d+" height="\d+"',
                          '<image width="%d" height="%d"' % size, text, count=1)
        if n != 1:
            raise ToolError("%s: no <image width height> to resize" % scene)
        with open(scene, "w", encoding="utf-8") as f:
            f.write(text)
    return scene


def render_synthpipe(a, scene, work, spp, seed=0, name="synthpipe"):
    out = os.path.join(work, name)
    cmd = [a.synthpipe, "render", scene, "--db", a.db, "--out", out, "--spp", str(spp),
           "--quiet"]
    if seed:
        cmd += ["--seed", str(seed)]
    if a.threads:
        cmd += ["--threads", str(a.threads)]
    exr = os.path.join(out, os.path.basename(scene)[:-4] + ".exr")
    log = os.path.join(work, name + ".log")
    if reusable(a, cmd, log, exr):
        return exr, 0.0
    shutil.rmtree(out, ignore_errors=True)
    t = run(cmd, "synthpipe render", log)
    if not os.path.isfile(exr):
        raise ToolError("synthpipe render wrote no %s" % exr)
    return exr, t


def render_cycles(a, scene, work, spp, seed=0, name="cycles"):
    exr = os.path.join(work, name + ".exr")
    cmd = [a.blender, "-b", "--factory-startup", "--python-exit-code", "1", "-P", SCRIPT, "--",
           "--scene", scene, "--db", a.db, "--out", exr, "--spp", str(spp),
           "--seed", str(seed), "--prim-dump", a.prim_dump]
    if a.threads:
        cmd += ["--threads", str(a.threads)]
    log = os.path.join(work, name + ".log")
    if reusable(a, cmd, log, exr):
        return exr, 0.0
    t = run(cmd, "blender (scene_to_blender.py)", log)
    if not os.path.isfile(exr):
        raise ToolError("blender wrote no %s" % exr)
    return exr, t


def compare_scene(a, scenario, size=None, pictures=None):
    name = os.path.splitext(os.path.basename(scenario))[0]
    work = os.path.join(a.work, name + ("-%dx%d" % size if size else ""))
    os.makedirs(work, exist_ok=True)
    spp = a.spp or DEFAULT_SPP.get(name, 512)
    scene = sample_scene(a, scenario, work, size)
    sp_exr, t_sp = render_synthpipe(a, scene, work, spp)
    cy_exr, t_cy = render_cycles(a, scene, work, spp)
    # a scene with a shadow catcher compares the Shadow Catcher pass (in
    # both multilayer EXRs), the ratio of the catcher's light with and
    # without the objects; every other scene the beauty
    catcher = '<ground mode="catcher"' in open(scene, encoding="utf-8").read()
    if catcher:
        sp = read_rgb(a.oiiotool, sp_exr, work, "ViewLayer.Shadow Catcher.")
        cy = read_rgb(a.oiiotool, cy_exr, work, "ViewLayer.Shadow Catcher.")
    else:
        sp = read_rgb(a.oiiotool, sp_exr, work, "ViewLayer.Combined.")
        cy = read_rgb(a.oiiotool, cy_exr, work)
    m = metrics(sp, cy)
    m.update(name=name, spp=spp, size="%dx%d" % (sp.shape[1], sp.shape[0]),
             t_synthpipe=t_sp, t_cycles=t_cy)
    if a.noise_floor or a.expected:
        cy2_exr, _ = render_cycles(a, scene, work, spp, seed=1, name="cycles-seed1")
        cy2 = read_rgb(a.oiiotool, cy2_exr, work,
                       "ViewLayer.Shadow Catcher." if catcher else "")
        m["noise_floor"] = float(np.abs(cy2 - cy).mean() / cy.mean())
    if a.expected:
        sp2_exr, t_sp2 = render_synthpipe(a, scene, work, spp, seed=1, name="synthpipe-seed1")
        m["t_synthpipe"] += t_sp2
        sp2 = read_rgb(a.oiiotool, sp2_exr, work,
                       "ViewLayer.Shadow Catcher." if catcher else "ViewLayer.Combined.")
        m["expected"] = expected_difference(sp, sp2, cy, cy2)
    if pictures:
        side_by_side(sp, cy, os.path.join(pictures, "cycles-%s.png" % name))
    return m


def report(m, threshold):
    # with the noise-free estimate, a scene also passes when the bound of
    # its expected images' relative RMS difference is within the threshold
    ok = m["rel_mad"] <= threshold or ("expected" in m and
                                       m["expected"]["rel_rms_bound"] <= threshold)
    line = ("%-12s %s %4d spp  rel_mad %.2f%%  bias %+.2f%% (R %+.2f%% G %+.2f%% B %+.2f%%)  "
            "mean %.4f vs %.4f" % (m["name"], m["size"], m["spp"], 100 * m["rel_mad"],
                                   100 * m["bias"], *[100 * b for b in m["bias_rgb"]],
                                   m["mean_synthpipe"], m["mean_cycles"]))
    if "noise_floor" in m:
        line += "  noise floor %.2f%%" % (100 * m["noise_floor"])
    if "expected" in m:
        e = m["expected"]
        line += ("\n    expected images: rel_rms %.2f%% (-1 se %.2f%%, +1 se %.2f%%; bound "
                 "%.2f%%)  bias %+.2f%% +- %.2f%%  [m %.3g +- %.2g; pairings %.3g +- %.2g, "
                 "%.3g +- %.2g]" %
                 (100 * e["rel_rms"], 100 * e["rel_rms_lo"], 100 * e["rel_rms_hi"],
                  100 * e["rel_rms_bound"], 100 * e["bias2"], 100 * e["bias2_se"], e["ms"],
                  e["ms_se"], *e["ms_pairings"][0], *e["ms_pairings"][1]))
    line += "  [synthpipe %.1f s, blender %.1f s]  %s" % (m["t_synthpipe"], m["t_cycles"],
                                                       "ok" if ok else "FAIL (> %.1f%%)" %
                                                       (100 * threshold))
    print(line, flush=True)
    return ok


def self_check(a, scenario, spp):
    """The estimator on cases with a known answer, with synthpipe alone:
    four renders of the scene (seeds 0-3); (0, 1) against (2, 3), the same
    renderer: expected difference 0; 1.05 x (0, 1) against (2, 3): the
    expected images differ by 5 % of c everywhere, so rel_rms must be
    0.05 sqrt(mean c^2) / mean c (mean c^2 estimated without bias by the
    product of renders 2 and 3) and the bias +5 %.  Passes when every figure
    is within 3 standard errors of its answer."""
    name = os.path.splitext(os.path.basename(scenario))[0]
    work = os.path.join(a.work, name + "-selfcheck")
    os.makedirs(work, exist_ok=True)
    scene = sample_scene(a, scenario, work)
    img = []
    for seed in range(4):
        exr, _ = render_synthpipe(a, scene, work, spp, seed=seed, name="synthpipe-seed%d" % seed)
        img.append(read_rgb(a.oiiotool, exr, work, "ViewLayer.Combined."))
    ok = True
    n = img[0].shape[0] * img[0].shape[1]
    for k, label in ((1.0, "same renderer"), (1.05, "x 1.05")):
        e = expected_difference(k * img[0], k * img[1], img[2], img[3])
        msq = (img[2] * img[3]).reshape(n, -1).mean(axis=1)
        want_ms = (k - 1) ** 2 * float(msq.mean())
        want = abs(k - 1) * np.sqrt(max(float(msq.mean()), 0.0)) / e["mean_c2"]
        good_m = abs(e["ms"] - want_ms) <= 3 * e["ms_se"]
        good_b = abs(e["bias2"] - (k - 1)) <= 3 * e["bias2_se"] + 1e-12
        naive = float(np.abs(k * img[0] - img[2]).mean() / img[2].mean())
        print("%-12s self-check %-13s %4d spp  rel_rms %.2f%% (want %.2f%%; m %.3g +- %.2g, "
              "want %.3g) %s  bias %+.2f%% +- %.2f%% (want %+.2f%%) %s  [rel_mad %.2f%%]" %
              (name, label, spp, 100 * e["rel_rms"], 100 * want, e["ms"], e["ms_se"], want_ms,
               "ok" if good_m else "FAIL", 100 * e["bias2"], 100 * e["bias2_se"], 100 * (k - 1),
               "ok" if good_b else "FAIL", 100 * naive), flush=True)
        ok &= good_m and good_b
    return ok


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--scene", action="append", required=True,
                   help="a comparison scenario (tests/cycles/NAME.xml); repeatable")
    p.add_argument("--db", required=True, help="the materials database folder")
    p.add_argument("--synthpipe", required=True, help="the synthpipe program")
    p.add_argument("--prim-dump", required=True, help="the prim_dump program (tests/prim_dump.c)")
    p.add_argument("--blender", default="blender", help="the blender program (default: blender)")
    p.add_argument("--oiiotool", default="oiiotool", help="oiiotool (default: oiiotool)")
    p.add_argument("--work", default="out/cycles", help="scratch folder (default out/cycles)")
    p.add_argument("--spp", type=int, help="samples per pixel for both renderers "
                   "(default: per scene, %s)" % ", ".join("%s %d" % kv for kv in DEFAULT_SPP.items()))
    p.add_argument("--threads", type=int, default=0, help="threads of each renderer (0: all)")
    p.add_argument("--threshold", type=float, default=0.03,
                   help="largest rel_mad that passes (default 0.03)")
    p.add_argument("--noise-floor", action="store_true",
                   help="also render Cycles with another seed and report their rel_mad")
    p.add_argument("--expected", action="store_true",
                   help="also render synthpipe with seed 1 and Cycles with seed 1 and report the "
                   "noise-free estimate of the difference of the expected images")
    p.add_argument("--pictures", metavar="DIR",
                   help="write side-by-side pictures DIR/cycles-NAME.png at --picture-size")
    p.add_argument("--picture-size", default="256x192", help="WxH of the pictures (256x192)")
    p.add_argument("--reuse", action="store_true",
                   help="keep the renders in WORK that an earlier run made with the same "
                   "commands instead of rendering again (to analyse them anew)")
    p.add_argument("--self-check", action="store_true",
                   help="check the noise-free estimator on known answers with synthpipe alone "
                   "(four seeds; no Blender)")
    a = p.parse_args()
    if a.spp is not None and a.spp < 1:
        p.error("--spp must be >= 1")
    tools = ("synthpipe", "oiiotool") if a.self_check else ("synthpipe", "prim_dump", "blender",
                                                            "oiiotool")
    for tool in tools:
        v = getattr(a, tool)
        if not shutil.which(v):
            p.error("--%s %s: not an executable program" % (tool.replace("_", "-"), v))
    for s in a.scene:
        if not os.path.isfile(s):
            p.error("--scene %s: no such file" % s)
    size = None
    if a.pictures:
        m = re.fullmatch(r"(\d+)x(\d+)", a.picture_size)
        if not m or int(m.group(1)) < 1 or int(m.group(2)) < 1:
            p.error("--picture-size must be WxH")
        size = (int(m.group(1)), int(m.group(2)))
        os.makedirs(a.pictures, exist_ok=True)
    os.makedirs(a.work, exist_ok=True)
    all_ok = True
    for s in a.scene:
        try:
            if a.self_check:
                all_ok &= self_check(a, s, a.spp or 64)
                continue
            m = compare_scene(a, s, size, a.pictures)
        except ToolError as e:
            print("%s: error: %s" % (os.path.basename(s), e), file=sys.stderr, flush=True)
            all_ok = False
            continue
        all_ok &= report(m, a.threshold)
    return 0 if all_ok else 1


if __name__ == "__main__":
    sys.exit(main())
