#!/usr/bin/env bash
# One shard of a synthpipe dataset: task I of a Slurm array of N tasks runs
#   synthpipe run ARGS... --out SHARDS/I --shard I/N --threads CPUS
# (docs/cluster.md).  Submitted by scripts/slurm/submit.sh as
#   sbatch --array=0-(N-1) shard.sbatch SYNTHPIPE N SHARDS ARGS...
# ARGS is the scenario and the options of `synthpipe run` other than --out,
# --shard and --threads (e.g. SCENARIO --db DIR --spp 16).
#
# Exit status: that of `synthpipe run`, except 3 (the shard is finished but
# some frames failed, each recorded in SHARDS/I/dataset.json) which is 0 here,
# so that the merge (afterok) still runs; merge then exits 3 and says how many
# frames failed.  A task that is requeued or submitted again resumes its
# shard: finished frames are kept.
#SBATCH --job-name=synthpipe-shard
#SBATCH --requeue
set -euo pipefail

if (($# < 4)); then
    echo "shard.sbatch: usage: shard.sbatch SYNTHPIPE N SHARDS SCENARIO [RUN-OPTION]..." >&2
    exit 2
fi
synthpipe=$1 count=$2 shards=$3
shift 3
index=${SLURM_ARRAY_TASK_ID:?shard.sbatch: not a task of an array job (sbatch --array=0-$((count - 1)))}
if ((index >= count)); then
    echo "shard.sbatch: task $index of an array of $count shards (submit with --array=0-$((count - 1)))" >&2
    exit 2
fi
# The CPUs Slurm gave the task (-c), not every core of the node; the dataset
# does not depend on the thread count.
threads=${SLURM_CPUS_PER_TASK:-1}

echo "shard.sbatch: shard $index/$count on $(hostname) with $threads threads: $synthpipe run $* --out $shards/$index" >&2
rc=0
"$synthpipe" run "$@" --out "$shards/$index" --shard "$index/$count" --threads "$threads" --quiet || rc=$?
if ((rc == 3)); then
    echo "shard.sbatch: shard $index/$count finished with failed frames (see $shards/$index/dataset.json)" >&2
    exit 0
fi
exit "$rc"
