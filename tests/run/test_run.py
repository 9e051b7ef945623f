#!/usr/bin/env python3
"""`synthpipe run` and `synthpipe merge` (docs/cli.md, docs/format-dataset.md).

    test_run.py SYNTHPIPE SOURCE_DIR WORK_DIR CASE

CASE is one of:

  kill      kill -9 at 10 moments (each chosen by the file being written when
            the process is killed: the first bookkeeping file, a scene
            description, an EXR -- checked to have been caught half-written --,
            the picture, an id map, the metadata, a frame's COCO file, a
            frame's record, a group COCO file, dataset.json), resuming after
            each; the final dataset is byte-identical to an uninterrupted run,
            no temporary file is left.
  resume    a finished dataset run again keeps every frame; a corrupt finished
            frame (one byte of its picture flipped, a file deleted) is
            detected, reported and rendered again; a changed scenario or
            --spp is refused with exit 2 and the folder left as it was;
            --force goes on.
  failed    a database whose one mesh is corrupt (a NaN vertex): its frames
            fail with the mesh's error, the others are done, exit status 3
            with the count, the COCO files hold exactly the frames that
            succeeded; a resume with the mesh repaired (and --force) finishes
            the failed frames only.
  shards    three shards merged equal the unsharded run byte for byte; 1 and 2
            threads give the same dataset; ids and file names are unique
            across splits and variants; the COCO files decode (RLE) to the
            instance maps read with OpenImageIO; every hash in dataset.json is
            the file's SHA-256 (hashlib); merge refuses a missing shard.

Prints what it checked; exit 0 when every check holds.
"""
import ctypes
import ctypes.util
import hashlib
import json
import os
import select
import shutil
import signal
import struct
import subprocess
import sys
import time

CLI, SRC, WORK, CASE = sys.argv[1:5]
DB = os.path.join(SRC, "materials_db")
SCENARIO = os.path.join(SRC, "tests", "fixtures", "run", "small.xml")
GROUPS = ["train", "train+dim", "val", "val+dim"]
FRAMES = 24

checks = 0


def check(cond, what):
    global checks
    if not cond:
        print("FAIL:", what)
        sys.exit(1)
    checks += 1


def run(out, *extra, scenario=SCENARIO, db=DB, expect=0):
    cmd = [CLI, "run", scenario, "--db", db, "--out", out, *extra]
    p = subprocess.run(cmd, capture_output=True, text=True)
    check(p.returncode == expect,
          f"{' '.join(cmd)}: exit {p.returncode}, expected {expect}\n{p.stdout}\n{p.stderr}")
    return p


def dataset_files(out):
    """Every file of the dataset (not .synthpipe/) -> its bytes' SHA-256."""
    files = {}
    for root, dirs, names in os.walk(out):
        rel_root = os.path.relpath(root, out)
        if rel_root.split(os.sep)[0] == ".synthpipe":
            continue
        for n in names:
            p = os.path.join(root, n)
            with open(p, "rb") as f:
                files[os.path.relpath(p, out)] = hashlib.sha256(f.read()).hexdigest()
    return files


def same_dataset(a, b, what):
    fa, fb = dataset_files(a), dataset_files(b)
    only_a = sorted(set(fa) - set(fb))
    only_b = sorted(set(fb) - set(fa))
    differ = sorted(k for k in set(fa) & set(fb) if fa[k] != fb[k])
    check(not only_a and not only_b and not differ,
          f"{what}: only in {a}: {only_a[:5]}, only in {b}: {only_b[:5]}, differ: {differ[:5]}")
    return len(fa)


def temporaries(out):
    return [os.path.join(r, n) for r, _, ns in os.walk(out) for n in ns if ".tmp-" in n]


def reference():
    ref = os.path.join(WORK, "reference")
    shutil.rmtree(ref, ignore_errors=True)
    run(ref, "--quiet")
    return ref


# --- inotify (Linux), to kill the process while a given file is written --------

IN_CREATE = 0x100
libc = ctypes.CDLL(ctypes.util.find_library("c"), use_errno=True)


class Watch:
    def __init__(self, dirs):
        self.fd = libc.inotify_init1(os.O_NONBLOCK)
        check(self.fd >= 0, "inotify_init1")
        self.wd = {}
        for d in dirs:
            wd = libc.inotify_add_watch(self.fd, d.encode(), IN_CREATE)
            check(wd >= 0, f"inotify_add_watch {d}")
            self.wd[wd] = d

    def events(self, timeout):
        r, _, _ = select.select([self.fd], [], [], timeout)
        if not r:
            return []
        try:
            data = os.read(self.fd, 65536)
        except BlockingIOError:
            return []
        out, i = [], 0
        while i < len(data):
            wd, mask, cookie, length = struct.unpack_from("iIII", data, i)
            name = data[i + 16:i + 16 + length].split(b"\0")[0].decode()
            out.append(os.path.join(self.wd[wd], name))
            i += 16 + length
        return out

    def close(self):
        os.close(self.fd)


def kill_when(out, pattern, nth):
    """Start the run and SIGKILL it when the nth file whose name contains
    pattern is created (temporary files included).  Returns the path that
    triggered the kill, or None when the run finished first."""
    watch = Watch([out, os.path.join(out, ".synthpipe")] + [os.path.join(out, g) for g in GROUPS])
    p = subprocess.Popen([CLI, "run", SCENARIO, "--db", DB, "--out", out, "--quiet"],
                         stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    seen, hit = 0, None
    deadline = time.monotonic() + 120
    while p.poll() is None and time.monotonic() < deadline:
        for path in watch.events(0.05):
            if pattern in os.path.basename(path):
                seen += 1
                if seen == nth:
                    os.kill(p.pid, signal.SIGKILL)
                    hit = path
                    break
        if hit:
            break
    p.wait()
    watch.close()
    if hit:
        check(p.returncode == -signal.SIGKILL, f"killed run: status {p.returncode}")
    return hit


def case_kill():
    ref = reference()
    out = os.path.join(WORK, "killed")
    shutil.rmtree(out, ignore_errors=True)
    # the folders exist from the start so that they can be watched (the run
    # creates them when missing)
    for d in [".synthpipe"] + GROUPS:
        os.makedirs(os.path.join(out, d))
    # (pattern of the file being created, which occurrence); each run
    # resumes the previous one's folder, so the occurrence counts within a run
    moments = [
        ("run.tmp-", 1),                 # the very start: the bookkeeping
        (".xml.tmp-", 2),                # a scene description
        (".exr.tmp-", 2),                # an EXR being written (checked below)
        (".png.tmp-", 3),                # a picture
        ("_instance.png.tmp-", 2),       # an id map
        (".json.tmp-", 4),               # a frame's metadata
        ("_coco.json.tmp-", 3),          # a frame's COCO file
        (".sha256.tmp-", 5),             # a frame's record: outputs whole, not yet done
        ("coco_instances.json.tmp-", 2), # a group's COCO file, after every frame
        ("dataset.json.tmp-", 1),        # the manifest, the very end
    ]
    killed = 0
    for pattern, nth in moments:
        exr_caught = False
        for attempt in range(8):
            before = set(temporaries(out))
            hit = kill_when(out, pattern, nth)
            check(hit is not None, f"kill at {pattern}: the run finished before it")
            killed += 1
            if pattern != ".exr.tmp-":
                break
            # the EXR was being written: its temporary file is still there,
            # the final name not (else try again at the next frame's EXR)
            left = set(temporaries(out)) - before
            final = hit.split(".tmp-")[0]
            if any(".exr.tmp-" in t for t in left) and not os.path.exists(final):
                exr_caught = True
                break
        if pattern == ".exr.tmp-":
            check(exr_caught, "a kill -9 during an EXR write (8 attempts)")
        print(f"killed at {pattern} #{nth}" +
              (f" (an EXR half-written, attempt {attempt + 1})" if exr_caught else ""))
    p = run(out)
    check("0 failed" in p.stdout, f"final run summary: {p.stdout}")
    check(not temporaries(out), f"temporary files left: {temporaries(out)}")
    n = same_dataset(ref, out, "after 10+ kill -9 and resumes")
    print(f"{killed} kill -9 at 10 moments (one during an EXR write), resumed: {n} files "
          "byte-identical to the uninterrupted run")


def case_resume():
    ref = reference()
    out = os.path.join(WORK, "resume")
    shutil.rmtree(out, ignore_errors=True)
    shutil.copytree(ref, out, symlinks=True)
    p = run(out)
    check(f"{FRAMES} kept from before" in p.stdout, f"resume of a finished dataset: {p.stdout}")
    same_dataset(ref, out, "resume of a finished dataset")
    # corrupt a finished frame: a flipped byte in a picture, a deleted id map
    with open(os.path.join(ref, "dataset.json")) as f:
        frames = json.load(f)["frames"]
    pic = os.path.join(out, frames[3]["files"]["image"]["path"])
    data = bytearray(open(pic, "rb").read())
    data[len(data) // 2] ^= 0x40
    open(pic, "wb").write(bytes(data))
    gone = os.path.join(out, frames[17]["files"]["instance"]["path"])
    os.unlink(gone)
    p = run(out)
    check(f"{pic}: does not match its hash; rendering the frame again" in p.stderr,
          f"corrupt picture reported: {p.stderr}")
    check(f"{gone}: does not match its hash" in p.stderr, f"missing id map reported: {p.stderr}")
    check(f"{FRAMES - 2} kept from before" in p.stdout, f"the others kept: {p.stdout}")
    same_dataset(ref, out, "after re-rendering two corrupt frames")
    print("finished dataset resumed: all kept; a corrupt picture and a deleted id map detected "
          "and rendered again: byte-identical")
    # a torn record (what a power loss can leave of an unsynced file): the
    # frame is not done, its files are removed and it is rendered again
    rec = os.path.join(out, frames[9]["stem"].rsplit("+", 1)[0], frames[9]["stem"] + ".sha256")
    data = open(rec, "rb").read()
    open(rec, "wb").write(data[:len(data) // 2])
    p = run(out)
    check(f"{rec}: does not match its hash" in p.stderr, f"torn record reported: {p.stderr}")
    same_dataset(ref, out, "after a torn record")
    # a write that fails (files limited to 8000 bytes: the EXR cannot be
    # written, as on a full disk): the run stops with the file and the
    # reason, exit 1, nothing of that frame left; the next run finishes
    for f in frames[20:]:
        folder = os.path.join(out, f["stem"].rsplit("+", 1)[0])
        for n in os.listdir(folder):
            if n.startswith(f["stem"]):
                os.unlink(os.path.join(folder, n))
    import resource

    def small_files():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (8000, 8000))
    cmd = [CLI, "run", SCENARIO, "--db", DB, "--out", out]
    p = subprocess.run(cmd, capture_output=True, text=True, preexec_fn=small_files)
    stem = frames[20]["stem"]
    check(p.returncode == 1 and f"{stem}.exr: cannot write" in p.stderr and "File too large" in p.stderr and
          "run the same command again to continue" in p.stderr,
          f"a failing write: exit {p.returncode}\n{p.stderr}")
    folder = os.path.join(out, stem.rsplit("+", 1)[0])
    check(not [n for n in os.listdir(folder) if n.startswith(stem)],
          "nothing of the frame whose write failed is left")
    check(not temporaries(out), f"temporary files left: {temporaries(out)}")
    check(not os.path.exists(os.path.join(out, "dataset.json")), "no dataset.json when stopped")
    run(out)
    same_dataset(ref, out, "after a failed write and a resume")
    print("a torn record, a write failing with EFBIG (as ENOSPC): reported, exit 1, nothing "
          "partial left; resumed: byte-identical")
    # a changed scenario: refused, nothing touched
    changed = os.path.join(WORK, "changed.xml")
    text = open(SCENARIO).read().replace('seed="7"', 'seed="8"')
    open(changed, "w").write(text)
    before = dataset_files(out)
    p = run(out, scenario=changed, expect=2)
    check("was started from a different scenario" in p.stderr and "--force" in p.stderr,
          f"changed scenario message: {p.stderr}")
    check(dataset_files(out) == before, "a refused run left the folder as it was")
    p = run(out, "--spp", "3", expect=2)
    check("was started from a different --spp (0 then, 3 now)" in p.stderr,
          f"changed --spp message: {p.stderr}")
    check(dataset_files(out) == before, "a refused run left the folder as it was")
    # a changed database: one file more in it
    db2 = os.path.join(WORK, "db-changed")
    shutil.rmtree(db2, ignore_errors=True)
    shutil.copytree(DB, db2)
    open(os.path.join(db2, "README.md"), "a").write("\nchanged\n")
    p = run(out, db=db2, expect=2)
    check("was started from a different database" in p.stderr,
          f"changed database message: {p.stderr}")
    print("changed scenario, --spp, database: refused with exit 2, folder untouched")
    # --force: frames whose scene changed are rendered again
    p = run(out, "--force", scenario=changed)
    fresh = os.path.join(WORK, "changed-fresh")
    shutil.rmtree(fresh, ignore_errors=True)
    run(fresh, "--quiet", scenario=changed)
    same_dataset(fresh, out, "--force with a changed scenario")
    print("--force with the changed scenario: the dataset of a fresh run of it")


def case_failed():
    db = os.path.join(WORK, "db-bad-mesh")
    shutil.rmtree(db, ignore_errors=True)
    shutil.copytree(DB, db)
    mesh = os.path.join(db, "meshes", "tire.spm")
    good = open(mesh, "rb").read()
    bad = bytearray(good)
    bad[28:32] = struct.pack("<f", float("nan"))   # vertex 0: x = NaN (docs/format-mesh.md)
    open(mesh, "wb").write(bytes(bad))
    out = os.path.join(WORK, "failed")
    shutil.rmtree(out, ignore_errors=True)
    p = run(out, db=db, expect=3)
    with open(os.path.join(out, "dataset.json")) as f:
        d = json.load(f)
    failed = [f for f in d["frames"] if f["status"] == "failed"]
    done = [f for f in d["frames"] if f["status"] == "done"]
    check(failed, "some frames use the tire")
    check(len(done) + len(failed) == FRAMES and d["frames_failed"] == len(failed) and
          d["frames_done"] == len(done), "counts in dataset.json")
    check(f"synthpipe run: {len(failed)} of {FRAMES} frames failed" in p.stderr,
          f"the count on stderr: {p.stderr}")
    for f in failed:
        check("tire.spm" in f["error"] and "not finite" in f["error"], f"error: {f['error']}")
        check("files" not in f, "a failed frame lists no files")
        folder = f["stem"].rsplit("+", 1)[0]
        left = [n for n in os.listdir(os.path.join(out, folder)) if n.startswith(f["stem"] + ".")
                or n.startswith(f["stem"] + "_")]
        check(left == [f["stem"] + ".error"], f"a failed frame leaves only its .error: {left}")
    # every failed frame's scene has the tire: its scene description is
    # resolved the same in a good run, whose frames we compare
    ref = reference()
    with open(os.path.join(ref, "dataset.json")) as f:
        ref_frames = {fr["id"]: fr for fr in json.load(f)["frames"]}
    for f in failed:
        scene = open(os.path.join(ref, ref_frames[f["id"]]["files"]["scene"]["path"])).read()
        check("meshes/tire.spm" in scene, f"frame {f['id']} has the tire")
    for f in done:
        check(f["files"] == ref_frames[f["id"]]["files"], f"done frame {f['id']} as in a good run")
    # COCO: exactly the frames that succeeded
    for g in d["groups"]:
        coco = json.load(open(os.path.join(out, g["coco"])))
        ids = [im["id"] for im in coco["images"]]
        want = [f["id"] for f in done if f["stem"].rsplit("+", 1)[0] == g["folder"]]
        check(ids == want, f"{g['coco']}: images {ids}, done {want}")
        check(all(a["image_id"] in ids for a in coco["annotations"]), "annotations of done frames")
    print(f"bad mesh: {len(failed)} frames failed with the mesh's error, {len(done)} done "
          "(identical to a good run), exit 3, COCO of the done frames")
    # repaired: the failed frames are tried again (the database changed: --force)
    open(mesh, "wb").write(good)
    p = run(out, "--force", db=db)
    check(f"{len(done)} kept from before" in p.stdout, f"repaired resume: {p.stdout}")
    files_ref, files_out = dataset_files(ref), dataset_files(out)
    check(files_ref == files_out, "repaired and resumed: the dataset of a good run")
    print("mesh repaired, resumed with --force: only the failed frames rendered; "
          "byte-identical to a good run")


def rle_decode(seg):
    h, w = seg["size"]
    flat = bytearray(h * w)
    pos, val = 0, 0
    for c in seg["counts"]:
        if val:
            flat[pos:pos + c] = b"\1" * c
        pos += c
        val ^= 1
    # column-major
    return [[flat[x * h + y] for x in range(w)] for y in range(h)]


def case_shards():
    import OpenImageIO as oiio
    ref = reference()
    t1 = os.path.join(WORK, "threads1")
    shutil.rmtree(t1, ignore_errors=True)
    run(t1, "--quiet", "--threads", "1")
    same_dataset(ref, t1, "1 thread against 2")
    shards = []
    for i in range(3):
        s = os.path.join(WORK, f"shard{i}")
        shutil.rmtree(s, ignore_errors=True)
        run(s, "--quiet", "--shard", f"{i}/3")
        shards.append(s)
        d = json.load(open(os.path.join(s, "dataset.json")))
        check(d["shard"]["index"] == i and d["shard"]["count"] == 3, "shard in dataset.json")
        check([f["id"] for f in d["frames"]] ==
              list(range(FRAMES * i // 3 + 1, FRAMES * (i + 1) // 3 + 1)), "a contiguous slice")
    merged = os.path.join(WORK, "merged")
    shutil.rmtree(merged, ignore_errors=True)
    p = subprocess.run([CLI, "merge", "--out", merged, shards[2], shards[0], shards[1]],
                       capture_output=True, text=True)
    check(p.returncode == 0, f"merge: {p.returncode} {p.stderr}")
    n = same_dataset(ref, merged, "3 shards merged against the unsharded run")
    print(f"3 shards merged (given out of order) == unsharded: {n} files byte-identical; "
          "1 thread == 2 threads")
    # a later run of the same command finds the merged dataset complete
    p = run(merged)
    check(f"{FRAMES} kept from before" in p.stdout, f"run on the merged folder: {p.stdout}")
    # a missing shard is refused
    bad = os.path.join(WORK, "merged-bad")
    p = subprocess.run([CLI, "merge", "--out", bad, shards[0], shards[2]],
                       capture_output=True, text=True)
    check(p.returncode == 2 and "are in none of the shards" in p.stderr,
          f"merge with a shard missing: {p.returncode} {p.stderr}")
    print("merge without shard 1/3: refused, exit 2")
    # progress: a bar on a terminal, lines otherwise, nothing with --quiet
    import pty
    tty = os.path.join(WORK, "tty")
    shutil.rmtree(tty, ignore_errors=True)
    master, slave = pty.openpty()
    proc = subprocess.Popen([CLI, "run", SCENARIO, "--db", DB, "--out", tty],
                            stdout=subprocess.PIPE, stderr=slave)
    os.close(slave)
    seen = b""
    while True:
        try:
            chunk = os.read(master, 4096)
        except OSError:
            break
        if not chunk:
            break
        seen += chunk
    summary = proc.stdout.read().decode()
    check(proc.wait() == 0, "run on a terminal")
    os.close(master)
    bars = [b for b in seen.decode().split("\r") if b.startswith("[")]
    check(len(bars) >= 2 and all("frames/s" in b and "ETA" in b for b in bars) and
          f"] {FRAMES}/{FRAMES} frames" in bars[-1], f"progress bar: {seen[-300:]!r}")
    check(summary.startswith(f"synthpipe run: {FRAMES} frames into {tty} in ") and
          "cache: " in summary, f"summary: {summary}")
    lines = os.path.join(WORK, "lines")
    shutil.rmtree(lines, ignore_errors=True)
    p = run(lines)
    plain = p.stderr.splitlines()
    check(plain and all(l.startswith("synthpipe run: ") and "frames/s, ETA" in l for l in plain) and
          plain[-1].startswith(f"synthpipe run: {FRAMES}/{FRAMES} frames") and "\r" not in p.stderr,
          f"plain progress lines: {p.stderr}")
    quiet = os.path.join(WORK, "quiet")
    shutil.rmtree(quiet, ignore_errors=True)
    p = run(quiet, "--quiet")
    check(p.stdout == "" and p.stderr == "", f"--quiet: {p.stdout!r} {p.stderr!r}")
    print(f"progress: {len(bars)} bar updates on a terminal, {len(plain)} plain lines otherwise, "
          "nothing with --quiet; summary with time, frames, failures, cache")
    # ids, names, hashes
    d = json.load(open(os.path.join(ref, "dataset.json")))
    check([f["id"] for f in d["frames"]] == list(range(1, FRAMES + 1)), "frame ids 1..T")
    check(sorted(g["folder"] for g in d["groups"]) == sorted(GROUPS), "groups")
    names = []
    for f in d["frames"]:
        for role, e in f["files"].items():
            names.append(os.path.basename(e["path"]))
            data = open(os.path.join(ref, e["path"]), "rb").read()
            check(hashlib.sha256(data).hexdigest() == e["sha256"], f"hash of {e['path']}")
    check(len(names) == len(set(names)), "file names unique across splits and variants")
    image_ids, ann_ids, image_names = [], [], []
    decoded = 0
    for g in d["groups"]:
        coco = json.load(open(os.path.join(ref, g["coco"])))
        image_ids += [im["id"] for im in coco["images"]]
        image_names += [im["file_name"] for im in coco["images"]]
        ann_ids += [a["id"] for a in coco["annotations"]]
        for im in coco["images"][:2]:
            stem = im["file_name"][:-4]
            inst = oiio.ImageBuf(os.path.join(ref, g["folder"], stem + "_instance.png"))
            pix = inst.get_pixels(oiio.UINT16)
            for a in (a for a in coco["annotations"] if a["image_id"] == im["id"]):
                mask = rle_decode(a["segmentation"])
                want = [[1 if pix[y][x][0] == a["instance"] else 0 for x in range(im["width"])]
                        for y in range(im["height"])]
                check(mask == want, f"RLE of annotation {a['id']}")
                check(sum(map(sum, mask)) == a["area"], "area = mask pixels")
                check(a["id"] == im["id"] * 65536 + a["instance"], "annotation id formula")
                decoded += 1
    check(len(image_ids) == FRAMES and len(set(image_ids)) == FRAMES, "image ids unique")
    check(len(set(ann_ids)) == len(ann_ids), "annotation ids unique across groups")
    check(len(set(image_names)) == FRAMES, "COCO file names unique across groups")
    check(decoded > 0, "some masks decoded")
    print(f"ids: {FRAMES} frames, {len(ann_ids)} annotations, unique across the 4 groups; "
          f"{decoded} COCO masks equal the instance PNGs; every hash checked")


os.makedirs(WORK, exist_ok=True)
{"kill": case_kill, "resume": case_resume, "failed": case_failed, "shards": case_shards}[CASE]()
print(f"ok: {checks} checks")
