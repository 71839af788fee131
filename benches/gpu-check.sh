#!/usr/bin/env bash
# The check to run the day a real GPU is at hand (or on any machine): the whole test suite on
# the device the loader picks (a discrete GPU before an integrated one before lavapipe), then
# `gouraud bench` at 3840x2160 on generated scenes, each once as is and once with the paths a
# discrete GPU takes forced where lavapipe would take others (staging uploads, rotated
# indices for flat shading, the readback copy), printing one JSON line per run.
#
#     benches/gpu-check.sh [OUT_DIR]        # OUT_DIR (default target/gpu-check) gets the logs
#
# Needs the Vulkan loader and a driver; the tests need the validation layer too (the
# script says so and goes on to the benchmark when it is missing). Nothing here is needed
# for CI: lavapipe runs every path already, forced.
set -uo pipefail
cd "$(dirname "$0")/.."
out="${1:-target/gpu-check}"
mkdir -p "$out"
status=0

echo "== device"
cargo run --release --quiet -- info | tee "$out/info.txt" || status=1

echo "== tests"
if [ -f /usr/share/vulkan/explicit_layer.d/VkLayer_khronos_validation.json ] \
    || ls /etc/vulkan/explicit_layer.d/*validation* >/dev/null 2>&1; then
    cargo test --release 2>&1 | tee "$out/tests.txt" | grep -E "^test result|FAILED|SKIPPED"
    [ "${PIPESTATUS[0]}" -eq 0 ] || status=1
else
    echo "no Khronos validation layer installed: tests skipped (apt-get install vulkan-validationlayers)"
fi

echo "== bench at 3840x2160"
scenes="$out/scenes"
mkdir -p "$scenes"
# A large smooth sphere (2M triangles, 4 lights) and a small flat one (8k triangles).
for spec in "large smooth 1024 1024" "small flat 64 64"; do
    set -- $spec
    cat > "$scenes/$1.toml" <<EOF
[output]
width = 3840
height = 2160

[camera]
eye = [0.0, 0.4, 2.6]
target = [0.0, 0.0, 0.0]
up = [0.0, 1.0, 0.0]
fovy = 45.0

[shading]
mode = "$2"
normals = "vertex"

[[light]]
position = [3.0, 3.0, 4.0]
color = [0.8, 0.8, 0.8]
[[light]]
position = [-3.0, 1.0, 2.0]
color = [0.3, 0.3, 0.5]
[[light]]
position = [0.0, -4.0, 1.0]
color = [0.2, 0.4, 0.2]
[[light]]
position = [0.0, 5.0, -3.0]
color = [0.3, 0.2, 0.2]

[[object]]
shape = "sphere"
stacks = $3
slices = $4
material = { ka = [0.1, 0.1, 0.1], kd = [0.6, 0.5, 0.4], ks = [0.5, 0.5, 0.5], shininess = 40.0 }
EOF
done
for scene in "$scenes"/large.toml "$scenes"/small.toml; do
    for forced in "" "GOURAUD_FORCE_STAGING=1 GOURAUD_NO_PROVOKING_VERTEX=1 GOURAUD_NO_HOST_READ=1"; do
        label="${forced:-as chosen}"
        echo "-- $(basename "$scene") ($label)"
        env $forced cargo run --release --quiet -- bench "$scene" --frames 30 --json \
            | tee -a "$out/bench.jsonl" || status=1
    done
done
exit $status
