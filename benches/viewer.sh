#!/bin/sh
# The viewer's benchmark (docs/performance.md, "gouraud-view"): two 70,000-triangle scenes in a
# three-pane split (flat, smooth, fragment) on lavapipe, the view at the scene's 1280x720 with
# the panel beside it (a 1600x720 window), interleaved round by round, each run printing its
# median frame time (--bench):
#   sphere: the built-in sphere shape, 141 stacks x 250 slices (2 * 250 * 140 = 70,000);
#   mesh:   an OBJ file written here, as a scan would be: a noisy sphere (the same grid
#           between latitudes -85 and +85 degrees, each radius moved by up to 2 %), 35,250
#           vertices in a scrambled order, 70,000 triangles, no normals in the file.
# Needs Xvfb and awk; runs its own X server.
#
#   sh benches/viewer.sh [ROUNDS] [FRAMES]      (release build: cargo build --release)
#   GOURAUD_VIEW_BEFORE=OLD-BINARY sh benches/viewer.sh ...   (each scene with both binaries in turn)
set -eu
rounds=${1:-5}
frames=${2:-60}
viewer=${GOURAUD_VIEW:-target/release/gouraud-view}
before=${GOURAUD_VIEW_BEFORE:-}
dir=$(mktemp -d)
trap 'kill "$xvfb" 2>/dev/null; rm -rf "$dir"' EXIT
scene() { # NAME OBJECT-LINES
    cat > "$dir/$1.toml" <<TOML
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
$2
material = { ka = [0.3, 0.0, 0.0], kd = [0.8, 0.0, 0.0], ks = [0.8, 0.8, 0.8], shininess = 80.0 }
TOML
}
scene sphere 'shape = "sphere"
stacks = 141
slices = 250'
scene mesh 'mesh = "noisy70k.obj"'
# 141 rings of 250 vertices; ring r and r+1 make 2 * 250 triangles: 2 * 250 * 140 = 70,000.
# Vertex k is written at position perm[k] (a Fisher-Yates shuffle with a fixed seed), so
# neighbours on the surface are far apart in the file.
awk -v rings=141 -v slices=250 'BEGIN {
    srand(28); n = rings * slices; pi = atan2(0, -1)
    for (k = 0; k < n; k++) perm[k] = k
    for (k = n - 1; k > 0; k--) { j = int(rand() * (k + 1)); t = perm[k]; perm[k] = perm[j]; perm[j] = t }
    for (k = 0; k < n; k++) at[perm[k]] = k
    for (p = 0; p < n; p++) {
        k = at[p]; r = int(k / slices); s = k % slices
        lat = (-85 + 170 * r / (rings - 1)) * pi / 180; lon = 2 * pi * s / slices
        rad = 1 + 0.02 * (2 * rand() - 1)
        printf "v %.6f %.6f %.6f\n", rad * cos(lat) * sin(lon), rad * sin(lat), rad * cos(lat) * cos(lon)
    }
    for (r = 0; r < rings - 1; r++) for (s = 0; s < slices; s++) {
        a = r * slices + s; b = r * slices + (s + 1) % slices; c = a + slices; d = b + slices
        printf "f %d %d %d\nf %d %d %d\n", perm[a] + 1, perm[b] + 1, perm[d] + 1, perm[a] + 1, perm[d] + 1, perm[c] + 1
    }
}' > "$dir/noisy70k.obj"
Xvfb -displayfd 3 -screen 0 1920x1080x24 -nolisten tcp 3>"$dir/display" >/dev/null 2>&1 &
xvfb=$!
while [ ! -s "$dir/display" ]; do sleep 0.1; done
export DISPLAY=":$(cat "$dir/display")"
echo "date: $(date -u '+%Y-%m-%d %H:%M UTC'); $(uptime)"
for round in $(seq "$rounds"); do
    for name in sphere mesh; do
        for binary in $before "$viewer"; do
            line=$("$binary" "$dir/$name.toml" --split flat,smooth,fragment --panel \
                --frames "$frames" --bench 2>&1 | grep 'bench:')
            label=$name
            [ -z "$before" ] || label="$name $binary"
            echo "round $round $label: ${line#gouraud-view: bench: }"
        done
    done
done
echo "after: $(uptime)"
