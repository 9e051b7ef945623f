#!/usr/bin/env bash
# The single-node cluster of scripts/slurm/local-cluster.sh (tests/slurm.cmake,
# test slurm_harness):
#   1. a trivial array job of 4 tasks runs, each task once with its own
#      SLURM_ARRAY_TASK_ID, and a job depending on it (afterok) runs after all
#      of them; the cluster's folder and every daemon are gone afterwards;
#   2. COMMAND's failure is the run's exit status, and the cluster is still
#      stopped and removed;
#   3. a run killed with SIGKILL (no chance to clean up) leaves its daemons,
#      and the next run stops them, removes that folder and works as the
#      first did (a second cluster: fresh ports, fresh folder).
# Exit 77 (skipped) only when slurm-wlm or munge is not installed (or not root).
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
cluster=$root/scripts/slurm/local-cluster.sh
work=${1:?usage: harness.sh WORKDIR}
rm -rf -- "$work"
mkdir -p -- "$work"
work=$(cd -- "$work" && pwd)

# Skipped (77, with the reason on stderr) when no cluster can be started here.
bash "$root/scripts/slurm/local-cluster.sh" check || exit $?

fail() { printf 'slurm_harness: FAIL: %s\n' "$*" >&2; exit 1; }

# Processes that mention FOLDER in their command line or environment.
procs_of() {
    local folder=$1 p
    for p in /proc/[0-9]*; do
        [[ "${p#/proc/}" == "$$" ]] && continue
        if tr '\0' '\n' 2>/dev/null <"$p/cmdline" | grep -qF "$folder" ||
            tr '\0' '\n' 2>/dev/null <"$p/environ" | grep -qF "$folder"; then
            printf '%s %s\n' "${p#/proc/}" "$(tr '\0' ' ' 2>/dev/null <"$p/cmdline")"
        fi
    done
}

assert_gone() {
    local folder=$1 left
    [[ ! -e "$folder" ]] || fail "$folder is still there"
    left=$(procs_of "$folder")
    [[ -z "$left" ]] || fail "processes of $folder still running: $left"
}

# The job run inside the cluster: an array of 4 tasks and a dependent job.
cat >"$work/task.sh" <<'EOF'
#!/bin/bash
printf '%s %s\n' "$SLURM_ARRAY_TASK_ID" "$SLURM_ARRAY_TASK_COUNT" >"$OUT/task-$SLURM_ARRAY_TASK_ID"
EOF
cat >"$work/after.sh" <<'EOF'
#!/bin/bash
cat "$OUT"/task-* >"$OUT/after"
EOF
cat >"$work/drive.sh" <<'EOF'
#!/bin/bash
set -euo pipefail
printf '%s\n' "$SP_SLURM_DIR" >"$OUT/cluster-dir"
array=$(sbatch --parsable --array=0-3 -c 1 -o "$OUT/slurm-%A_%a.out" --export=ALL "$WORK/task.sh")
sbatch --wait --dependency="afterok:$array" -c 1 -o "$OUT/slurm-after.out" --export=ALL \
    "$WORK/after.sh" >/dev/null
EOF

one_run() {
    local out=$1 dir
    mkdir -p -- "$out"
    OUT=$out WORK=$work bash "$cluster" run -- bash "$work/drive.sh" ||
        fail "the run in $out exited with status $?"
    dir=$(cat "$out/cluster-dir")
    printf '0 4\n1 4\n2 4\n3 4\n' | cmp -s - "$out/after" ||
        fail "the dependent job saw: $(cat "$out/after" 2>/dev/null || echo nothing)"
    assert_gone "$dir"
    printf 'slurm_harness: run in %s: 4 tasks, then the dependent job; %s removed, no process left\n' \
        "$out" "$dir"
}

# 1
one_run "$work/first"

# 2: COMMAND's status passes through and the cluster is still stopped.
mkdir -p "$work/failing"
rc=0
OUT=$work/failing bash "$cluster" run -- \
    bash -c 'printf "%s\n" "$SP_SLURM_DIR" >"$OUT/cluster-dir"; exit 3' || rc=$?
((rc == 3)) || fail "a command that exits 3 gave the run status $rc"
assert_gone "$(cat "$work/failing/cluster-dir")"
echo 'slurm_harness: a failing command: status 3 passed through, cluster removed'

# 3: kill -9 the harness from inside; its cluster stays until the next run.
mkdir -p "$work/killed"
rc=0
OUT=$work/killed bash "$cluster" run -- \
    bash -c 'printf "%s\n" "$SP_SLURM_DIR" >"$OUT/cluster-dir"; kill -KILL $PPID' || rc=$?
((rc == 137)) || fail "the killed run gave status $rc, not 137"
killed=$(cat "$work/killed/cluster-dir")
[[ -n "$(procs_of "$killed")" ]] || fail "the killed run left no daemon (the test proves nothing)"
one_run "$work/after-kill"
assert_gone "$killed"
assert_gone "$(dirname "$killed")"
echo "slurm_harness: the cluster of a killed run ($killed) was stopped and removed by the next run"
