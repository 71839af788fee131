#!/usr/bin/env bash
# One task of a report job array: runs shard SLURM_ARRAY_TASK_ID of SHARDS of the report's
# sweep and writes DIR/shards/shard-I-of-SHARDS.json. Submitted by submit.sh
# (docs/cluster.md):
#
#   sbatch --array=0-$((SHARDS-1)) report.sbatch SCENE DIR SHARDS [REPORT_OPTIONS...]
#
# The array index is the shard index (`--shard auto --shard-count SHARDS` reads it from
# SLURM_ARRAY_TASK_ID and refuses an array that does not fit), so that re-running chosen
# indices (--array=3,7) runs exactly those shards.
#SBATCH --ntasks=1
set -euo pipefail
[ $# -ge 3 ] || { echo "usage: report.sbatch SCENE DIR SHARDS [REPORT_OPTIONS...]" >&2; exit 2; }
scene=$1 out=$2 shards=$3
shift 3
: "${SLURM_ARRAY_TASK_ID:?not an array task: submit with sbatch --array (submit.sh does)}"
echo "gouraud report: task $SLURM_ARRAY_TASK_ID of job ${SLURM_ARRAY_JOB_ID:-?} on $(hostname)"
exec "${GOURAUD:-gouraud}" report "$scene" --out "$out/shards" \
    --shard auto --shard-count "$shards" "$@"
