"""The Kubernetes manifests of scripts/kubernetes/ outside Kubernetes
(tests/kubernetes.cmake, test kubernetes_manifests; docs/cluster.md).

No cluster runs here, so this checks what can be checked without one:
  1. the manifests agree with each other and with the image: the shard Job
     is Indexed, its SHARDS is its completions and the merge Job's SHARDS;
     both Jobs use the same image, NAME, DATA and volume (the claim of
     storage.yaml, mounted at DATA); THREADS is the shard container's CPU
     limit; SCENARIO and DB are folders the Containerfile copies into the
     image;
  2. their commands do the job: the shard command of each completion index
     0 ... completions-1 (JOB_COMPLETION_INDEX set as the Job controller
     sets it) and then the merge command, run by bash with the manifests'
     environment (SCENARIO, DB and DATA pointed at tests/slurm/tiny.xml, the
     bundled database and a work folder), give a dataset equal byte for
     byte to one `synthpipe run`.

usage: python3 manifests.py SYNTHPIPE WORKDIR
"""
import os
import re
import shutil
import subprocess
import sys

import yaml

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
KDIR = os.path.join(ROOT, "scripts", "kubernetes")


def fail(msg):
    sys.exit("kubernetes_manifests: FAIL: " + msg)


def load(name):
    with open(os.path.join(KDIR, name), encoding="utf-8") as f:
        docs = [d for d in yaml.safe_load_all(f) if d]
    if len(docs) != 1:
        fail(f"{name}: {len(docs)} documents, expected 1")
    return docs[0]


def env_of(container):
    return {e["name"]: e for e in container.get("env", [])}


def value(container, name, where):
    e = env_of(container).get(name)
    if e is None or "value" not in e:
        fail(f"{where}: no value for {name}")
    return e["value"]


def only_container(job, where):
    spec = job["spec"]["template"]["spec"]
    if len(spec["containers"]) != 1:
        fail(f"{where}: {len(spec['containers'])} containers, expected 1")
    if spec.get("restartPolicy") != "Never":
        fail(f"{where}: restartPolicy {spec.get('restartPolicy')}, expected Never")
    return spec, spec["containers"][0]


def check_consistency(storage, shards, merge):
    if storage["kind"] != "PersistentVolumeClaim" or shards["kind"] != "Job" or merge["kind"] != "Job":
        fail("kinds: expected a PersistentVolumeClaim and two Jobs")
    if "ReadWriteMany" not in storage["spec"]["accessModes"]:
        fail("storage.yaml: the volume must be ReadWriteMany (every node mounts it)")
    if shards["spec"].get("completionMode") != "Indexed":
        fail("shards-job.yaml: completionMode is not Indexed")
    completions = shards["spec"]["completions"]
    sspec, shard = only_container(shards, "shards-job.yaml")
    mspec, merger = only_container(merge, "merge-job.yaml")
    n_shard = int(value(shard, "SHARDS", "shards-job.yaml"))
    n_merge = int(value(merger, "SHARDS", "merge-job.yaml"))
    if not completions == n_shard == n_merge:
        fail(f"completions {completions}, SHARDS {n_shard} (shards) and {n_merge} (merge) differ")
    for name in ("NAME", "DATA"):
        a, b = value(shard, name, "shards-job.yaml"), value(merger, name, "merge-job.yaml")
        if a != b:
            fail(f"{name}: {a!r} in shards-job.yaml, {b!r} in merge-job.yaml")
    if shard["image"] != merger["image"]:
        fail(f"images differ: {shard['image']} and {merger['image']}")
    threads = env_of(shard).get("THREADS", {}).get("valueFrom", {}).get("resourceFieldRef", {})
    if threads.get("resource") != "limits.cpu" or threads.get("containerName") != shard["name"]:
        fail(f"shards-job.yaml: THREADS is not the shard container's CPU limit: {threads}")
    if "cpu" not in shard.get("resources", {}).get("limits", {}):
        fail("shards-job.yaml: no CPU limit for THREADS")
    data = value(shard, "DATA", "shards-job.yaml")
    claim = storage["metadata"]["name"]
    for where, spec, c in (("shards-job.yaml", sspec, shard), ("merge-job.yaml", mspec, merger)):
        vols = {v["name"]: v for v in spec["volumes"]}
        mounts = [m for m in c["volumeMounts"] if m["mountPath"] == data]
        if len(mounts) != 1:
            fail(f"{where}: nothing mounted at DATA ({data})")
        vol = vols.get(mounts[0]["name"], {})
        if vol.get("persistentVolumeClaim", {}).get("claimName") != claim:
            fail(f"{where}: {data} is not the claim {claim} of storage.yaml")
    # SCENARIO and DB: inside folders the image holds.
    with open(os.path.join(ROOT, "scripts", "container", "Containerfile"), encoding="utf-8") as f:
        copies = dict(re.findall(r"^COPY (\S+) (/opt/\S+)$", f.read(), re.M))
    image_dirs = {dst: src for src, dst in copies.items()}
    for name in ("SCENARIO", "DB"):
        path = value(shard, name, "shards-job.yaml")
        src = next((os.path.join(ROOT, image_dirs[d], os.path.relpath(path, d))
                    for d in image_dirs if path == d or path.startswith(d + "/")), None)
        if src is None or not os.path.exists(src):
            fail(f"shards-job.yaml: {name} {path} is not in the image (Containerfile COPY: {copies})")
    return completions


def command_of(container, where):
    cmd = container["command"]
    if cmd[:2] != ["bash", "-c"] or len(cmd) != 3:
        fail(f"{where}: the command is not bash -c SCRIPT: {cmd}")
    return cmd[2]


def run_script(script, env, where):
    r = subprocess.run(["bash", "-c", script], env=env, capture_output=True, text=True)
    if r.returncode != 0:
        fail(f"{where}: exit status {r.returncode}\n{r.stdout}{r.stderr}")


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    synthpipe, work = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
    storage, shards, merge = load("storage.yaml"), load("shards-job.yaml"), load("merge-job.yaml")
    count = check_consistency(storage, shards, merge)
    print(f"kubernetes_manifests: the manifests agree ({count} shards, Indexed, one volume)")

    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    scenario = os.path.join(ROOT, "tests", "slurm", "tiny.xml")
    db = os.path.join(ROOT, "materials_db")
    r = subprocess.run([synthpipe, "run", scenario, "--db", db, "--out",
                        os.path.join(work, "single"), "--quiet"])
    if r.returncode != 0:
        fail(f"synthpipe run (one process): exit status {r.returncode}")

    # The program is `synthpipe` on PATH, as in the image.
    bindir = os.path.join(work, "bin")
    os.makedirs(bindir)
    os.symlink(synthpipe, os.path.join(bindir, "synthpipe"))
    base = {"PATH": bindir + os.pathsep + os.environ.get("PATH", "/usr/bin:/bin"),
            "HOME": work, "LANG": "C.UTF-8"}
    data = os.path.join(work, "data")
    os.makedirs(data)
    overrides = {"SCENARIO": scenario, "DB": db, "DATA": data}

    def environment(container, extra):
        env = dict(base)
        for name, e in env_of(container).items():
            if "value" in e:
                env[name] = e["value"]
        env["THREADS"] = "1"  # resourceFieldRef limits.cpu, resolved by Kubernetes
        env.update(overrides)
        env.update(extra)
        return env

    _, shard = only_container(shards, "shards-job.yaml")
    _, merger = only_container(merge, "merge-job.yaml")
    for i in range(count):
        run_script(command_of(shard, "shards-job.yaml"),
                   environment(shard, {"JOB_COMPLETION_INDEX": str(i)}),
                   f"shards-job.yaml, completion index {i}")
    run_script(command_of(merger, "merge-job.yaml"), environment(merger, {}), "merge-job.yaml")

    name = value(shard, "NAME", "shards-job.yaml")
    merged = os.path.join(data, name)
    r = subprocess.run(["diff", "-r", "-x", ".synthpipe", os.path.join(work, "single"), merged],
                       capture_output=True, text=True)
    if r.returncode != 0:
        fail("the merged dataset differs from the one-process run:\n" + r.stdout[:2000] + r.stderr)
    nfiles = sum(len(f) for d, _, f in os.walk(merged) if "/.synthpipe" not in d + "/")
    shard_dirs = sorted(os.listdir(os.path.join(data, name + ".shards")))
    if shard_dirs != [str(i) for i in range(count)]:
        fail(f"shard folders {shard_dirs}")
    print(f"kubernetes_manifests: {count} shard commands and the merge command give "
          f"{nfiles} files equal byte for byte to the one-process run")


main()
