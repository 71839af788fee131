#!/usr/bin/env bash
# Renders the image set that "every image byte-identical" speaks of, with one gouraud binary,
# into a folder: every example scene in flat, smooth and per-fragment mode, every example mesh
# as a bare model, a turntable, the overlays and the decomposition of one scene. Run it with
# the binary before a change and after, then compare the two folders:
#
#   benches/same-images.sh OLD/gouraud /tmp/before
#   benches/same-images.sh target/release/gouraud /tmp/after
#   diff -r /tmp/before /tmp/after && echo identical
#
# A scene that a binary refuses leaves its exit status and message in FOLDER/NAME.status, so
# the comparison covers refusals too. Two cores: about two minutes in release.
set -u
bin=$(readlink -f "$1")
out=$2
cd "$(dirname "$0")/.."
mkdir -p "$out"
run() { # NAME ARGS...
    local name=$1
    shift
    "$bin" render "$@" -o "$out/$name.png" >/dev/null 2>"$out/$name.err"
    echo "exit $?" >"$out/$name.status"
    # Messages name the output folder and the render's time: neither is part of the picture.
    sed -E -e "s#$out#OUT#g" -e 's/, [0-9.]+ m?s\)/)/' "$out/$name.err" >>"$out/$name.status"
    rm -f "$out/$name.err"
}
for scene in examples/*.toml examples/*/*.toml; do
    name=$(echo "${scene#examples/}" | tr / _)
    name=${name%.toml}
    for mode in flat smooth fragment; do
        run "$name.$mode" "$scene" --mode "$mode"
    done
done
for mesh in examples/meshes/*.obj examples/extreme/meshes/*.obj; do
    [ -f "$mesh" ] || continue
    name=$(echo "${mesh#examples/}" | tr / _)
    run "model_${name%.obj}" "$mesh"
done
run default
run overlays examples/vertex-highlight.toml --overlay wireframe,normals,vertices,provoking,lights
run overlays-flat examples/flat.toml --overlay wireframe,normals,vertices,provoking,lights
run decompose examples/full-model-three-lights.toml --decompose
mkdir -p "$out/turntable"
"$bin" render examples/smooth.toml --turntable 6 -o "$out/turntable/%02d.png" >/dev/null 2>&1
echo "exit $?" >"$out/turntable.status"
echo "same-images: $(find "$out" -name '*.png' | wc -l) pictures in $out"
