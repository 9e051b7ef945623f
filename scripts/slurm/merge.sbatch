#!/usr/bin/env bash
# The merge of a synthpipe dataset rendered by a Slurm array (docs/cluster.md):
#   synthpipe merge --out OUT SHARDS/0 ... SHARDS/(N-1)
# Submitted by scripts/slurm/submit.sh after the array, with
# --dependency=afterok:ARRAY_JOB (it runs once every shard succeeded) as
#   sbatch merge.sbatch SYNTHPIPE N SHARDS OUT
# Exit status: that of `synthpipe merge` (3: frames failed, listed in
# OUT/dataset.json).
#SBATCH --job-name=synthpipe-merge
set -euo pipefail

if (($# != 4)); then
    echo "merge.sbatch: usage: merge.sbatch SYNTHPIPE N SHARDS OUT" >&2
    exit 2
fi
synthpipe=$1 count=$2 shards=$3 out=$4
dirs=()
for ((i = 0; i < count; i++)); do
    dirs+=("$shards/$i")
done
echo "merge.sbatch: merging $count shards of $shards into $out on $(hostname)" >&2
exec "$synthpipe" merge --out "$out" "${dirs[@]}" --quiet
