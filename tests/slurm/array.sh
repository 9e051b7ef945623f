#!/usr/bin/env bash
# The Slurm array job of scripts/slurm/ on a real single-node cluster
# (tests/slurm.cmake, test slurm_array; docs/cluster.md):
#   1. one process: synthpipe run tests/slurm/tiny.xml (16 frames in 4 groups)
#      into WORK/single, with 2 threads;
#   2. on a cluster started by scripts/slurm/local-cluster.sh:
#      scripts/slurm/submit.sh --shards 4 --wait: an array of 4 tasks, one
#      shard each (1 thread), and the merge job after them (afterok) into
#      WORK/merged; Slurm's records of the jobs are kept;
#   3. WORK/merged equals WORK/single byte for byte, file for file (the
#      bookkeeping folder .synthpipe/ aside); the 4 shards were 4 array tasks
#      that completed, each held a non-empty slice and together all 16
#      frames, and the merge started after the last of them ended;
#   4. a submission whose shards fail (the program exits 1) is not merged:
#      submit.sh --wait exits 1 naming the failed shards, and the merge job is
#      cancelled, not left pending;
#   5. frames that fail (a copy of the database with one HDRI zeroed: 2 of
#      the 16 frames, in shards 0 and 1) do not stop the array: their shards'
#      tasks complete, the merge runs, submit.sh --wait exits 3 like the
#      one-process run, and the two datasets (the failures recorded in
#      dataset.json) are equal byte for byte.
# Exit 77 (skipped) only when slurm-wlm or munge is not installed (or not root).
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
synthpipe=${1:?usage: array.sh SYNTHPIPE WORKDIR}
work=${2:?usage: array.sh SYNTHPIPE WORKDIR}
scenario=$root/tests/slurm/tiny.xml
db=$root/materials_db
frames=16

# Skipped (77, with the reason on stderr) when no cluster can be started here.
bash "$root/scripts/slurm/local-cluster.sh" check || exit $?

fail() { printf 'slurm_array: FAIL: %s\n' "$*" >&2; exit 1; }

rm -rf -- "$work"
mkdir -p -- "$work"
work=$(cd -- "$work" && pwd)

# 1. The one-process run.
"$synthpipe" run "$scenario" --db "$db" --out "$work/single" --threads 2 --quiet ||
    fail "synthpipe run (one process) exited with status $?"

# The database of 5: one HDRI zeroed (same size, so `check` passes and the
# frames under it fail when rendered).
cp -rL -- "$db" "$work/bad-db"
hdri=$work/bad-db/hdri/city.exr
head -c "$(stat -c %s "$hdri")" /dev/zero >"$hdri.new"
mv -- "$hdri.new" "$hdri"
rc=0
"$synthpipe" run "$scenario" --db "$work/bad-db" --out "$work/bad-single" --threads 2 --quiet \
    2>"$work/bad-single-stderr.txt" || rc=$?
((rc == 3)) || fail "synthpipe run with a zeroed HDRI exited $rc, not 3"

# 2. The array and the merge on the cluster.
cat >"$work/drive.sh" <<'EOF'
#!/bin/bash
set -euo pipefail
ids=$(bash "$ROOT/scripts/slurm/submit.sh" --shards 4 --synthpipe "$SYNTHPIPE" --wait --poll 1 \
    -- "$SCENARIO" --db "$DB" --out "$WORK/merged")
read -r array merge <<<"$ids"
scontrol show job -o "$array" >"$WORK/array-jobs.txt"
scontrol show job -o "$merge" >"$WORK/merge-job.txt"

# 4. Shards that fail: no merge.
rc=0
bash "$ROOT/scripts/slurm/submit.sh" --shards 4 --synthpipe /bin/false --wait --poll 1 \
    -- "$SCENARIO" --db "$DB" --out "$WORK/failing" >"$WORK/failing-ids.txt" \
    2>"$WORK/failing-stderr.txt" || rc=$?
read -r array merge <"$WORK/failing-ids.txt"
scontrol show job -o "$merge" >"$WORK/failing-merge-job.txt"
printf '%s\n' "$rc" >"$WORK/failing-status.txt"

# 5. Frames that fail: merged all the same, status 3.
rc=0
ids=$(bash "$ROOT/scripts/slurm/submit.sh" --shards 4 --synthpipe "$SYNTHPIPE" --wait --poll 1 \
    -- "$SCENARIO" --db "$WORK/bad-db" --out "$WORK/bad-merged" 2>"$WORK/bad-stderr.txt") || rc=$?
printf '%s\n' "$rc" >"$WORK/bad-status.txt"
read -r array merge <<<"$ids"
scontrol show job -o "$array" >"$WORK/bad-array-jobs.txt"
EOF
ROOT=$root SYNTHPIPE=$synthpipe SCENARIO=$scenario DB=$db WORK=$work \
    bash "$root/scripts/slurm/local-cluster.sh" run -- bash "$work/drive.sh" || {
    rc=$?
    ((rc == 77)) && exit 77
    for f in "$work"/merged.shards/logs/*; do
        [[ -f "$f" ]] && { echo "--- $f"; cat "$f"; } >&2
    done
    fail "the cluster run exited with status $rc"
}

# 3. The merged dataset is the one-process dataset.
[[ -f "$work/single/dataset.json" ]] || fail "the one-process run wrote no dataset.json"
diff -r -x .synthpipe "$work/single" "$work/merged" >"$work/diff.txt" 2>&1 ||
    fail "the merged dataset differs from the one-process run: $(head -n 20 "$work/diff.txt")"
files=$(cd "$work/merged" && find . -path ./.synthpipe -prune -o -type f -print | wc -l)

python3 - "$work" "$frames" <<'EOF'
import json, re, sys
work, frames = sys.argv[1], int(sys.argv[2])
def fail(msg):
    sys.exit("slurm_array: FAIL: " + msg)
merged = json.load(open(f"{work}/merged/dataset.json"))
if merged["frames_total"] != frames or merged["frames_done"] != frames:
    fail(f"merged dataset: {merged['frames_done']} of {merged['frames_total']} frames done, expected {frames}")
if "shard" in merged:
    fail("the merged dataset.json still names a shard")
ids = []
for i in range(4):
    d = json.load(open(f"{work}/merged.shards/{i}/dataset.json"))
    s = d.get("shard")
    if not s or s["index"] != i or s["count"] != 4:
        fail(f"shard folder {i}: dataset.json names shard {s}")
    got = [f["id"] for f in d["frames"]]
    if not got:
        fail(f"shard {i} holds no frame")
    ids += got
if ids != list(range(1, frames + 1)):
    fail(f"the shards' frames, in shard order, are {ids}, not 1..{frames}")

def fields(line):
    return dict(m.groups() for m in re.finditer(r"(\w+)=(\S*)", line))
tasks = [fields(l) for l in open(f"{work}/array-jobs.txt") if l.strip()]
if sorted(t.get("ArrayTaskId") for t in tasks) != ["0", "1", "2", "3"]:
    fail(f"array tasks: {[t.get('ArrayTaskId') for t in tasks]}, expected 0 1 2 3")
for t in tasks:
    if t["JobState"] != "COMPLETED":
        fail(f"array task {t['ArrayTaskId']}: {t['JobState']}")
merge = fields(open(f"{work}/merge-job.txt").read())
if merge["JobState"] != "COMPLETED":
    fail(f"merge job: {merge['JobState']}")
last_end = max(t["EndTime"] for t in tasks)
if merge["StartTime"] < last_end:
    fail(f"the merge started at {merge['StartTime']}, before the last shard ended ({last_end})")
print(f"slurm_array: 4 array tasks (shards of {', '.join(str(len(json.load(open(f'{work}/merged.shards/{i}/dataset.json'))['frames'])) for i in range(4))} frames), "
      f"merge at {merge['StartTime']} after the last shard ended at {last_end}")
EOF
echo "slurm_array: the merged dataset ($files files, $frames frames) equals the one-process run byte for byte"

# 4. The failing submission.
rc=$(cat "$work/failing-status.txt")
((rc == 1)) || fail "submit.sh --wait with failing shards exited $rc, not 1"
grep -q 'a shard failed' "$work/failing-stderr.txt" ||
    fail "submit.sh did not say a shard failed: $(cat "$work/failing-stderr.txt")"
grep -q 'shard 0: FAILED' "$work/failing-stderr.txt" ||
    fail "submit.sh did not name the failed shards: $(cat "$work/failing-stderr.txt")"
grep -q 'JobState=CANCELLED' "$work/failing-merge-job.txt" ||
    fail "the merge of failed shards is not cancelled: $(cat "$work/failing-merge-job.txt")"
[[ ! -e "$work/failing" ]] || fail "the failed submission wrote $work/failing"
echo "slurm_array: failing shards: submit.sh exited 1 naming them, the merge was cancelled, nothing merged"

# 5. Failed frames.
rc=$(cat "$work/bad-status.txt")
((rc == 3)) || fail "submit.sh --wait with failing frames exited $rc, not 3: $(cat "$work/bad-stderr.txt")"
grep -q 'some frames failed' "$work/bad-stderr.txt" ||
    fail "submit.sh did not say frames failed: $(cat "$work/bad-stderr.txt")"
[[ $(grep -c 'JobState=COMPLETED' "$work/bad-array-jobs.txt") == 4 ]] ||
    fail "not every shard task completed with failing frames: $(cat "$work/bad-array-jobs.txt")"
diff -r -x .synthpipe "$work/bad-single" "$work/bad-merged" >"$work/bad-diff.txt" 2>&1 ||
    fail "with failing frames the merged dataset differs from the one-process run: $(head -n 20 "$work/bad-diff.txt")"
failed=$(python3 -c 'import json, sys; d = json.load(open(sys.argv[1])); print(d["frames_failed"])' \
    "$work/bad-merged/dataset.json")
((failed > 0)) || fail "the zeroed HDRI failed no frame (the case proves nothing)"
echo "slurm_array: $failed failed frames: every shard task completed, the merge ran, status 3, equal to the one-process run"
