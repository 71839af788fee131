#!/bin/sh
# The viewer's benchmark (docs/performance.md, "gouraud-view"): a 70,000-triangle sphere in a
# three-pane split (flat, smooth, fragment) at 1280x720 on lavapipe, panel shown and hidden,
# interleaved, each run printing its median frame time (--bench). Needs Xvfb; runs its own.
#
#   sh benches/viewer.sh [ROUNDS] [FRAMES]      (release build: cargo build --release)
set -eu
rounds=${1:-5}
frames=${2:-60}
viewer=${GOURAUD_VIEW:-target/release/gouraud-view}
dir=$(mktemp -d)
trap 'kill "$xvfb" 2>/dev/null; rm -rf "$dir"' EXIT
# 2 * slices * (stacks - 1) = 2 * 250 * 140 = 70,000 triangles.
cat > "$dir/sphere70k.toml" <<'TOML'
ambient = [0.2, 0.2, 0.2]
[output]
width = 1280
height = 720
background = [0.05, 0.05, 0.08]
[camera]
eye = [0.0, 0.4, 3.2]
target = [0.0, 0.0, 0.0]
up = [0.0, 1.0, 0.0]
fovy = 45.0
near = 0.5
far = 20.0
[shading]
normals = "vertex"
[[light]]
position = [2.0, 3.0, 4.0]
space = "world"
color = [1.0, 1.0, 1.0]
[[object]]
shape = "sphere"
stacks = 141
slices = 250
material = { ka = [0.3, 0.0, 0.0], kd = [0.8, 0.0, 0.0], ks = [0.8, 0.8, 0.8], shininess = 80.0 }
TOML
Xvfb -displayfd 3 -screen 0 1280x720x24 -nolisten tcp 3>"$dir/display" >/dev/null 2>&1 &
xvfb=$!
while [ ! -s "$dir/display" ]; do sleep 0.1; done
export DISPLAY=":$(cat "$dir/display")"
echo "date: $(date -u '+%Y-%m-%d %H:%M UTC'); $(uptime)"
for round in $(seq "$rounds"); do
    for panel in --panel --no-panel; do
        line=$("$viewer" "$dir/sphere70k.toml" --split flat,smooth,fragment --size 1280x720 \
            --frames "$frames" --bench "$panel" 2>&1 | grep 'bench:')
        echo "round $round $panel: ${line#gouraud-view: bench: }"
    done
done
echo "after: $(uptime)"
