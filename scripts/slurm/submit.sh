#!/usr/bin/env bash
# Render a synthpipe dataset on a Slurm cluster: an array job of N shards and
# a merge job that runs once all of them succeeded (docs/cluster.md).
#
#   scripts/slurm/submit.sh --shards N [SUBMIT-OPTION]... -- RUN-ARGUMENT...
#
# RUN-ARGUMENTs are those of `synthpipe run` (docs/cli.md#synthpipe-run):
# SCENARIO --db DIR --out DIR [--spp N] [--cache-mb N] [--force]; --shard and
# --threads are set per task.  Task I of the array job runs
#   synthpipe run RUN-ARGUMENTS --out SHARDS/I --shard I/N --threads CPUS
# (scripts/slurm/shard.sbatch), and the merge job, submitted with
# --dependency=afterok:ARRAY, runs
#   synthpipe merge --out OUT SHARDS/0 ... SHARDS/(N-1)
# (scripts/slurm/merge.sbatch).  The dataset in OUT is byte-identical to that
# of one `synthpipe run` without --shard.  Every node must see the same
# folders (a shared file system) and the same synthpipe program.
#
# SUBMIT-OPTIONs:
#   --shards N          the number of shards, array tasks 0 ... N-1 (required)
#   --cpus C            CPUs (render threads) per shard task (default 1)
#   --max-parallel K    at most K shards at once (--array=0-(N-1)%K)
#   --shards-dir DIR    the shards' folders DIR/0 ... and logs DIR/logs/
#                       (default: OUT.shards beside OUT)
#   --synthpipe PATH    the program (default: $SYNTHPIPE, else synthpipe on
#                       PATH, else build/synthpipe of this source tree)
#   --sbatch OPTION     one more option for both sbatch calls (repeatable),
#                       e.g. --sbatch --partition=render --sbatch --time=4:00:00
#   --wait              wait for the merge job; exit with its status
#   --poll SECONDS      how often --wait asks slurmctld (default 10)
#
# Prints "ARRAY_JOB_ID MERGE_JOB_ID" on stdout, what it did on stderr.
# Exit status: 0 submitted (with --wait: the merge succeeded); 2 bad command
# line (nothing submitted); 1 sbatch failed, or with --wait a shard or the
# merge failed (the failed tasks and their log files are named); with --wait,
# 3 when the dataset is finished but some frames failed (see OUT/dataset.json).
set -euo pipefail

prog=submit.sh
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
usage() {
    printf '%s: %s\n' "$prog" "$*" >&2
    printf 'usage: scripts/slurm/submit.sh --shards N [--cpus C] [--max-parallel K] [--shards-dir DIR]\n' >&2
    printf '         [--synthpipe PATH] [--sbatch OPTION]... [--wait] [--poll SECONDS] -- RUN-ARGUMENT...\n' >&2
    exit 2
}
die() { printf '%s: error: %s\n' "$prog" "$*" >&2; exit 1; }
note() { printf '%s: %s\n' "$prog" "$*" >&2; }
is_count() { [[ "$1" =~ ^[0-9]+$ ]] && (($1 >= 1)); }

# Make PATH absolute (relative to the current folder) without resolving links.
absolute() {
    case $1 in
    /*) printf '%s\n' "$1" ;;
    *) printf '%s/%s\n' "$PWD" "$1" ;;
    esac
}

shards='' cpus=1 max_parallel='' shards_dir='' synthpipe=${SYNTHPIPE:-} wait=0 poll=10
sbatch_extra=()
while (($# > 0)); do
    case $1 in
    --shards | --cpus | --max-parallel | --shards-dir | --synthpipe | --sbatch | --poll)
        (($# >= 2)) || usage "$1 needs a value"
        case $1 in
        --shards) shards=$2 ;;
        --cpus) cpus=$2 ;;
        --max-parallel) max_parallel=$2 ;;
        --shards-dir) shards_dir=$2 ;;
        --synthpipe) synthpipe=$2 ;;
        --sbatch) sbatch_extra+=("$2") ;;
        --poll) poll=$2 ;;
        esac
        shift 2
        ;;
    --wait) wait=1; shift ;;
    --) shift; break ;;
    *) usage "unexpected '$1' (the arguments of synthpipe run come after --)" ;;
    esac
done
[[ -n "$shards" ]] || usage "--shards N is required"
is_count "$shards" || usage "--shards: not a positive number '$shards'"
is_count "$cpus" || usage "--cpus: not a positive number '$cpus'"
[[ -z "$max_parallel" ]] || is_count "$max_parallel" ||
    usage "--max-parallel: not a positive number '$max_parallel'"
is_count "$poll" || usage "--poll: not a positive number '$poll'"

# The arguments of `synthpipe run`: take --out out, refuse what is set per task.
run_args=() out=''
while (($# > 0)); do
    case $1 in
    --out) (($# >= 2)) || usage "--out needs a value"; out=$2; shift 2 ;;
    --out=*) out=${1#--out=}; shift ;;
    --shard | --shard=* | --threads | --threads=*)
        usage "${1%%=*} is set for each task by submit.sh (--shards, --cpus)" ;;
    --quiet) shift ;; # the tasks run quietly anyway
    --db | --spp | --cache-mb)
        (($# >= 2)) || usage "$1 needs a value"
        run_args+=("$1" "$2")
        shift 2
        ;;
    *) run_args+=("$1"); shift ;;
    esac
done
[[ -n "$out" ]] || usage "no --out DIR among the arguments of synthpipe run"
((${#run_args[@]} > 0)) || usage "no SCENARIO among the arguments of synthpipe run"
out=$(absolute "$out")
shards_dir=$(absolute "${shards_dir:-$out.shards}")

if [[ -z "$synthpipe" ]]; then
    synthpipe=$(command -v synthpipe 2>/dev/null || true)
    [[ -n "$synthpipe" ]] || synthpipe=$here/../../build/synthpipe
fi
[[ -x "$synthpipe" ]] || die "$synthpipe: no such program (build it, or give --synthpipe PATH)"
synthpipe=$(absolute "$synthpipe")

command -v sbatch >/dev/null 2>&1 || die "sbatch not found: this needs a Slurm client (Debian: slurm-client)"
mkdir -p -- "$shards_dir/logs"

array_spec=0-$((shards - 1))
[[ -z "$max_parallel" ]] || array_spec+="%$max_parallel"
array=$(sbatch --parsable "${sbatch_extra[@]}" --array="$array_spec" --cpus-per-task="$cpus" \
    --output="$shards_dir/logs/shard-%A_%a.out" \
    "$here/shard.sbatch" "$synthpipe" "$shards" "$shards_dir" "${run_args[@]}") ||
    die "sbatch of the shards failed"
array=${array%%;*}
merge=$(sbatch --parsable "${sbatch_extra[@]}" --dependency="afterok:$array" --cpus-per-task=1 \
    --output="$shards_dir/logs/merge-%j.out" \
    "$here/merge.sbatch" "$synthpipe" "$shards" "$shards_dir" "$out") || {
    scancel "$array" 2>/dev/null || true
    die "sbatch of the merge failed (the shards, job $array, were cancelled)"
}
merge=${merge%%;*}
note "job $array: $shards shards into $shards_dir/0 ... $shards_dir/$((shards - 1)) (logs in $shards_dir/logs/)"
note "job $merge: merge into $out once job $array succeeded"
printf '%s %s\n' "$array" "$merge"
((wait)) || exit 0

# --wait: follow the merge job until it ends.
field() { grep -o "\\b$1=[^ ]*" <<<"$2" | head -n 1 | cut -d= -f2-; }

# The array's tasks that did not complete, with their logs.
report_shards() {
    local line id state code bad=0
    while IFS= read -r line; do
        [[ -n "$line" ]] || continue
        id=$(field ArrayTaskId "$line")
        state=$(field JobState "$line")
        code=$(field ExitCode "$line")
        if [[ "$state" != COMPLETED ]]; then
            note "shard $id: $state (exit code $code), log $shards_dir/logs/shard-${array}_$id.out"
            bad=$((bad + 1))
        fi
    done < <(scontrol show job -o "$array" 2>/dev/null | sort -t= -k4,4n || true)
    ((bad > 0)) || note "every shard of job $array completed"
}

while :; do
    line=$(scontrol show job -o "$merge" 2>&1) || die "job $merge: $line"
    state=$(field JobState "$line")
    reason=$(field Reason "$line")
    case $state in
    COMPLETED)
        note "job $merge: the dataset is in $out"
        exit 0
        ;;
    PENDING)
        if [[ "$reason" == DependencyNeverSatisfied ]]; then
            report_shards
            scancel "$merge" 2>/dev/null || true
            die "job $merge: not merged, a shard failed (the merge was cancelled)"
        fi
        ;;
    RUNNING | CONFIGURING | COMPLETING | REQUEUED | REQUEUE_HOLD | REQUEUE_FED | RESIZING | SUSPENDED | SIGNALING | STAGE_OUT) ;;
    *)
        code=$(field ExitCode "$line")
        if [[ "$state" == FAILED && "${code%%:*}" == 3 ]]; then
            note "job $merge: the dataset is in $out, but some frames failed (see $out/dataset.json)"
            exit 3
        fi
        if [[ "$state" == CANCELLED && "$reason" == DependencyNeverSatisfied ]]; then
            report_shards
            die "job $merge: not merged, a shard failed (the merge was cancelled)"
        fi
        report_shards
        die "job $merge: $state (exit code $code, reason $reason), log $shards_dir/logs/merge-$merge.out"
        ;;
    esac
    sleep "$poll"
done
