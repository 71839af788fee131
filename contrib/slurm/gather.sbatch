#!/usr/bin/env bash
# Gathers a finished job array (submit.sh runs it with --dependency=afterok, so only once
# every task has succeeded; docs/cluster.md):
#
#   sbatch gather.sbatch turntable DIR FRAMES FPS   # DIR/frames -> DIR/turntable.png, .gif
#   sbatch gather.sbatch report DIR                 # DIR/shards -> DIR/report.md, ...
#
# Both refuse an incomplete set (a missing frame or shard is named) and write atomically.
#SBATCH --ntasks=1
set -euo pipefail
gouraud=${GOURAUD:-gouraud}
case ${1:-} in
turntable)
    [ $# -eq 4 ] || { echo "usage: gather.sbatch turntable DIR FRAMES FPS" >&2; exit 2; }
    out=$2 frames=$3 fps=$4
    "$gouraud" assemble "$out/frames/%04d.png" --frames "$frames" --fps "$fps" \
        -o "$out/turntable.png"
    # A GIF counts in hundredths of a second: it cannot play faster than 50 fps.
    if [ "$fps" -le 50 ]; then
        "$gouraud" assemble "$out/frames/%04d.png" --frames "$frames" --fps "$fps" \
            -o "$out/turntable.gif"
    else
        echo "gather: no turntable.gif: a GIF cannot play $fps fps (50 at most)"
    fi
    ;;
report)
    [ $# -eq 2 ] || { echo "usage: gather.sbatch report DIR" >&2; exit 2; }
    out=$2
    exec "$gouraud" report --merge "$out/shards" --out "$out"
    ;;
*)
    echo "usage: gather.sbatch turntable DIR FRAMES FPS | report DIR" >&2
    exit 2
    ;;
esac
