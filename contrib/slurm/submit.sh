#!/usr/bin/env bash
# Submits a gouraud turntable or report as a Slurm job array, and the job that gathers it
# (assemble or merge) to run once every task has succeeded. Prints both job ids. See
# docs/cluster.md.
#
#   submit.sh SCENE --out DIR --turntable FRAMES [--tasks N] [--fps F] [--only LIST]
#             [--sbatch OPTION]... [-- RENDER_OPTIONS...]
#   submit.sh SCENE --out DIR --report [--tasks N] [--only LIST]
#             [--sbatch OPTION]... [-- REPORT_OPTIONS...]
#
# DIR must be on a file system every node sees. It gets frames/ (or shards/), logs/ (one
# %A_%a.out per task, gather_%j.out) and the gathered result: turntable.png (animated PNG) and
# turntable.gif, or the report. --only LIST re-runs chosen shards of an earlier submission
# (the same SCENE, DIR, FRAMES and --tasks; LIST as in sbatch --array, e.g. 3,7) and gathers
# again. --sbatch passes an option to the array's sbatch (e.g. --sbatch --gres=gpu:1);
# sbatch's own SBATCH_* variables (SBATCH_PARTITION, SBATCH_ACCOUNT, SBATCH_TIMELIMIT) reach
# both jobs. GOURAUD names the gouraud binary (default: the one on PATH); it must be at the
# same path on every node.
#
# Output, on standard output: two lines, "array=JOBID" and "gather=JOBID".
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
usage() {
    sed -n '5,9p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//' >&2
    exit "${1:-2}"
}
fail() {
    echo "submit.sh: $*" >&2
    exit 2
}

scene="" out="" kind="" frames="" tasks="" fps=25 only=""
sbatch_options=()
while [ $# -gt 0 ]; do
    case $1 in
    --out) out=${2:?--out needs a folder}; shift 2 ;;
    --turntable) kind=turntable; frames=${2:?--turntable needs a frame count}; shift 2 ;;
    --report) kind=report; shift ;;
    --tasks) tasks=${2:?--tasks needs a count}; shift 2 ;;
    --fps) fps=${2:?--fps needs a rate}; shift 2 ;;
    --only) only=${2:?--only needs a list of indices}; shift 2 ;;
    --sbatch) sbatch_options+=("${2:?--sbatch needs an option}"); shift 2 ;;
    --) shift; break ;;
    -h | --help) usage 0 ;;
    -*) fail "unknown option '$1' (see --help)" ;;
    *) [ -z "$scene" ] || fail "more than one scene: '$scene' and '$1'"; scene=$1; shift ;;
    esac
done
[ -n "$scene" ] || usage
[ -n "$out" ] || fail "--out DIR is required (a folder every node sees)"
[ -n "$kind" ] || fail "say --turntable FRAMES or --report"
[ -f "$scene" ] || fail "scene '$scene': no such file"
is_count() { [[ $1 =~ ^[1-9][0-9]*$ ]]; }
if [ "$kind" = turntable ]; then
    is_count "$frames" || fail "--turntable '$frames': expected a frame count of at least 1"
    # Eight tasks, or one per frame for shorter turntables.
    tasks=${tasks:-$((frames < 8 ? frames : 8))}
    is_count "$tasks" || fail "--tasks '$tasks': expected a count of at least 1"
    [ "$tasks" -le "$frames" ] || fail "--tasks $tasks: more tasks than the $frames frames"
else
    tasks=${tasks:-4}
    is_count "$tasks" || fail "--tasks '$tasks': expected a count of at least 1"
fi
[[ $fps =~ ^[1-9][0-9]{0,2}$|^1000$ ]] || fail "--fps '$fps': expected a whole number from 1 to 1000"
array=${only:-0-$((tasks - 1))}
[[ $array =~ ^[0-9,-]+$ ]] || fail "--only '$only': expected indices such as 3,7 or 2-5"

# The tasks may start in another folder, on another node: absolute paths.
gouraud=$(command -v "${GOURAUD:-gouraud}") ||
    fail "no gouraud binary ('${GOURAUD:-gouraud}'): put it on PATH or set GOURAUD"
scene=$(realpath "$scene")
mkdir -p "$out/logs"
out=$(realpath "$out")
export GOURAUD=$gouraud

job_id() { cut -d';' -f1; } # sbatch --parsable prints JOBID or JOBID;CLUSTER
if [ "$kind" = turntable ]; then
    mkdir -p "$out/frames"
    array_id=$(sbatch --parsable --array="$array" --job-name=gouraud-turntable \
        --output="$out/logs/%A_%a.out" "${sbatch_options[@]}" \
        "$here/turntable.sbatch" "$scene" "$out" "$frames" "$tasks" "$@" | job_id)
    gather_args=(turntable "$out" "$frames" "$fps")
else
    mkdir -p "$out/shards"
    array_id=$(sbatch --parsable --array="$array" --job-name=gouraud-report \
        --output="$out/logs/%A_%a.out" "${sbatch_options[@]}" \
        "$here/report.sbatch" "$scene" "$out" "$tasks" "$@" | job_id)
    gather_args=(report "$out")
fi
# afterok: only once every task succeeded; a failed task cancels the gather rather than
# leaving it pending for ever.
gather_id=$(sbatch --parsable --dependency="afterok:$array_id" --kill-on-invalid-dep=yes \
    --job-name="gouraud-gather" --output="$out/logs/gather_%j.out" \
    "$here/gather.sbatch" "${gather_args[@]}" | job_id)
echo "submit.sh: $kind of $scene: array job $array_id (tasks $array of $tasks), gather job \
$gather_id after it; logs in $out/logs" >&2
echo "array=$array_id"
echo "gather=$gather_id"
