#!/usr/bin/env bash
# One task of a turntable job array: renders shard SLURM_ARRAY_TASK_ID of SHARDS into
# DIR/frames/%04d.png (frames I, I+SHARDS, ...; each written atomically, so a task killed
# mid-frame leaves no partial PNG and running the same index again completes the set).
# Submitted by submit.sh (docs/cluster.md):
#
#   sbatch --array=0-$((SHARDS-1)) turntable.sbatch SCENE DIR FRAMES SHARDS [RENDER_OPTIONS...]
#
# --shard-count makes the array index the shard index, so that re-running chosen indices
# (--array=3,7) renders exactly those shards.
#SBATCH --ntasks=1
set -euo pipefail
[ $# -ge 4 ] || { echo "usage: turntable.sbatch SCENE DIR FRAMES SHARDS [RENDER_OPTIONS...]" >&2; exit 2; }
scene=$1 out=$2 frames=$3 shards=$4
shift 4
echo "gouraud turntable: task ${SLURM_ARRAY_TASK_ID:-?} of job ${SLURM_ARRAY_JOB_ID:-?} on $(hostname)"
exec "${GOURAUD:-gouraud}" render "$scene" --turntable "$frames" --shard auto \
    --shard-count "$shards" -o "$out/frames/%04d.png" "$@"
