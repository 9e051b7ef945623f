#!/usr/bin/env python3
"""`synthpipe run`: throughput and memory over long runs (bench/README.md).

    bench_run.py SYNTHPIPE [--throughput-frames N] [--memory-frames N]
                 [--memory-size WxH] [--skip-throughput] [--skip-memory]

Throughput: the bundled default (scenarios/default.xml) at 640x480 and its
own 32 spp, the first N frames of its frame order (`--shard`, default 16 of
64), in a fresh folder: wall seconds, CPU seconds, frames per hour.

Memory: the default's scene content with N samples (default 10 000) on a
small image (default 32x24 at 1 spp, so that 10 000 frames fit in minutes),
one split: the process's resident set (VmRSS of /proc/PID/status) sampled
every 0.25 s and matched with the run's progress lines to give the RSS when
1 000, 2 000, ... frames were done, and the peak (VmHWM).  Flat means the
figure at 10 000 frames is that at 1 000.

Prints figures; asserts nothing.  Work folder: a temporary directory,
removed at the end.
"""
import os
import re
import shutil
import subprocess
import sys
import tempfile
import threading
import time

CLI = sys.argv[1]
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DB = os.path.join(ROOT, "materials_db")
args = sys.argv[2:]


def opt(name, default):
    return args[args.index(name) + 1] if name in args else default


def scenario_copy(path, samples=None, image=None):
    text = open(os.path.join(ROOT, "scenarios", "default.xml")).read()
    if samples:
        text = re.sub(r'samples="\d+"', f'samples="{samples}"', text, count=1)
    if image:
        text = re.sub(r'<image [^>]*/>', image, text, count=1)
    open(path, "w").write(text)


def rss_kib(pid, key="VmRSS"):
    try:
        for line in open(f"/proc/{pid}/status"):
            if line.startswith(key + ":"):
                return int(line.split()[1])
    except OSError:
        return None
    return None


work = tempfile.mkdtemp(prefix="bench_run.")
try:
    if "--skip-throughput" not in args:
        n = int(opt("--throughput-frames", "16"))
        sc = os.path.join(work, "default-640.xml")
        scenario_copy(sc, image='<image width="640" height="480" spp="32"/>')
        out = os.path.join(work, "throughput")
        shard = f"0/{64 // n}" if 64 % n == 0 else None
        cmd = [CLI, "run", sc, "--db", DB, "--out", out, "--quiet"]
        if shard and n < 64:
            cmd += ["--shard", shard]
        t0 = time.monotonic()
        r0 = os.times()
        p = subprocess.run(cmd)
        r1 = os.times()
        wall = time.monotonic() - t0
        cpu = (r1.children_user - r0.children_user) + (r1.children_system - r0.children_system)
        print(f"throughput: default at 640x480, 32 spp, {n} frames"
              f"{' (shard ' + shard + ')' if shard and n < 64 else ''}: exit {p.returncode}, "
              f"{wall:.1f} s wall, {cpu:.1f} s CPU, {wall / n:.2f} s/frame, "
              f"{3600 * n / wall:.0f} frames/hour ({os.cpu_count()} cores; "
              f"{3600 * n / cpu:.0f} frames per CPU-hour)")
        sys.stdout.flush()
    if "--skip-memory" not in args:
        n = int(opt("--memory-frames", "10000"))
        w, h = opt("--memory-size", "32x24").split("x")
        sc = os.path.join(work, "default-long.xml")
        scenario_copy(sc, samples=n, image=f'<image width="{w}" height="{h}" spp="1"/>')
        out = os.path.join(work, "memory")
        p = subprocess.Popen([CLI, "run", sc, "--db", DB, "--out", out],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        samples = []   # (time, rss KiB)
        progress = []  # (time, frames done)

        def read_progress():
            for line in p.stderr:
                m = re.match(r"synthpipe run: (\d+)/(\d+) frames", line)
                if m:
                    progress.append((time.monotonic(), int(m.group(1))))
        th = threading.Thread(target=read_progress)
        th.start()
        t0 = time.monotonic()
        peak = 0
        while p.poll() is None:
            r = rss_kib(p.pid)
            hwm = rss_kib(p.pid, "VmHWM")
            if r:
                samples.append((time.monotonic(), r))
            if hwm:
                peak = max(peak, hwm)
            time.sleep(0.25)
        th.join()
        summary = p.stdout.read()
        wall = time.monotonic() - t0
        print(f"memory: default scene content, {w}x{h} at 1 spp, {n} frames: exit "
              f"{p.returncode}, {wall:.0f} s ({3600 * n / wall:.0f} frames/hour)")
        print("  " + summary.strip().replace("\n", "\n  "))

        def rss_at(t):
            best = min(samples, key=lambda s: abs(s[0] - t)) if samples else (0, 0)
            return best[1]
        # the RSS when the progress lines reported k frames done
        print("  frames done -> RSS (MiB), at the progress lines (every 10 s):")
        marks = sorted(set([1000 * k for k in range(1, n // 1000 + 1)] + [n]))
        for k in marks:
            line = next((pr for pr in progress if pr[1] >= k), None)
            if line:
                print(f"    {line[1]:6d} -> {rss_at(line[0]) / 1024:7.1f}")
        first = [s[1] for s in samples[len(samples) // 10:len(samples) // 5]]
        last = [s[1] for s in samples[-len(samples) // 10:]]
        if first and last:
            print(f"  RSS median in the 2nd tenth of the run {sorted(first)[len(first) // 2] / 1024:.1f}"
                  f" MiB, in the last tenth {sorted(last)[len(last) // 2] / 1024:.1f} MiB; "
                  f"peak (VmHWM) {peak / 1024:.1f} MiB")
finally:
    shutil.rmtree(work, ignore_errors=True)
