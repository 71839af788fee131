#!/usr/bin/env python3
"""The same mesh's frame by file format (docs/performance.md, "The same mesh's frame by
format"): one sphere written as OBJ (with and without `vn`), binary PLY (with and without
normals) and binary STL, each drawn by the scene `gouraud render MODEL --save-scene` writes for
it, measured by `gouraud bench --json`, interleaved (every file with every binary in each
round), then printed as a Markdown table of medians over the rounds.

    python3 benches/formats.py [--gouraud BIN ...] [--stacks 500 --slices 1000]
        [--size 1920x1080] [--rounds 3] [--frames 10]

Two or more --gouraud binaries (e.g. main's before and after a change) run side by side in
the same rounds. Needs numpy.
"""
import argparse
import json
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np


def sphere(stacks, slices):
    """Positions on the unit sphere (a vertex per pole, rings between) and CCW triangles."""
    theta = np.pi * np.arange(1, stacks) / stacks
    phi = 2 * np.pi * np.arange(slices) / slices
    t, p = np.meshgrid(theta, phi, indexing="ij")
    ring = np.stack([np.sin(t) * np.cos(p), np.cos(t), np.sin(t) * np.sin(p)], -1)
    positions = np.vstack([[0, 1, 0], ring.reshape(-1, 3), [0, -1, 0]]).astype(np.float32)
    last = len(positions) - 1
    j = np.arange(slices)

    def vid(i, j):
        return 1 + i * slices + (j % slices)

    faces = [np.stack([np.zeros(slices, int), vid(0, j + 1), vid(0, j)], -1)]
    for i in range(stacks - 2):
        a, b, c, d = vid(i, j), vid(i, j + 1), vid(i + 1, j), vid(i + 1, j + 1)
        faces += [np.stack([a, b, d], -1), np.stack([a, d, c], -1)]
    faces.append(np.stack([np.full(slices, last), vid(stacks - 2, j), vid(stacks - 2, j + 1)], -1))
    return positions, np.vstack(faces).astype(np.int32)


def write_files(dir, positions, faces):
    """Every file of the table; the PLY's normals are the OBJ text's, read back."""
    text = lambda rows, tag: "".join(f"{tag} %.6f %.6f %.6f\n" % tuple(r) for r in rows)
    one = faces + 1
    (dir / "vn.obj").write_text(
        text(positions, "v") + text(positions, "vn")
        + "".join("f %d//%d %d//%d %d//%d\n" % (a, a, b, b, c, c) for a, b, c in one)
    )
    (dir / "v.obj").write_text(
        text(positions, "v") + "".join("f %d %d %d\n" % tuple(f) for f in one)
    )
    normals = np.array([[float("%.6f" % x) for x in p] for p in positions], np.float32)
    for name, columns in (("n.ply", [positions, normals]), ("xyz.ply", [positions])):
        props = "".join(f"property float {c}\n" for c in "x y z nx ny nz".split()[: 3 * len(columns)])
        header = (
            f"ply\nformat binary_little_endian 1.0\nelement vertex {len(positions)}\n{props}"
            f"element face {len(faces)}\nproperty list uchar int vertex_indices\nend_header\n"
        )
        records = np.zeros(len(faces), dtype=[("n", "u1"), ("i", "<i4", 3)])
        records["n"], records["i"] = 3, faces
        (dir / name).write_bytes(
            header.encode() + np.hstack(columns).astype("<f4").tobytes() + records.tobytes()
        )
    tri = positions[faces]
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    rows = np.zeros(len(faces), dtype=[("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")])
    rows["n"], rows["v"] = n, tri
    (dir / "mesh.stl").write_bytes(b"\0" * 80 + np.uint32(len(faces)).tobytes() + rows.tobytes())
    return [("OBJ v vn f v//vn", "vn.obj"), ("OBJ v f", "v.obj"), ("PLY x y z nx ny nz", "n.ply"),
            ("PLY x y z", "xyz.ply"), ("STL", "mesh.stl")]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--gouraud", action="append", help="binary (repeat to compare)")
    ap.add_argument("--stacks", type=int, default=500)
    ap.add_argument("--slices", type=int, default=1000)
    ap.add_argument("--size", default="1920x1080")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--frames", type=int, default=10)
    args = ap.parse_args()
    binaries = args.gouraud or ["target/release/gouraud"]
    width, height = args.size.split("x")
    with tempfile.TemporaryDirectory() as tmp:
        dir = Path(tmp)
        files = write_files(dir, *sphere(args.stacks, args.slices))
        for _, name in files:
            subprocess.run(
                [binaries[0], "render", name, "--width", width, "--height", height,
                 "--save-scene", f"{name}.toml", "-o", f"{name}.png"],
                cwd=dir, check=True, capture_output=True,
            )
        runs = {}
        for _ in range(args.rounds):
            for label, name in files:
                for binary in binaries:
                    out = subprocess.run(
                        [binary, "bench", f"{name}.toml", "--frames", str(args.frames), "--json"],
                        cwd=dir, check=True, capture_output=True, text=True,
                    )
                    runs.setdefault((label, binary), []).append(json.loads(out.stdout))
    print(f"| file | binary | vertices | frame median (per round) | median | floor | page faults / frame | load |")
    print("|---|---|---:|---|---:|---:|---:|---:|")
    for (label, binary), rs in runs.items():
        ms = lambda k: [r[k] * 1e3 for r in rs]
        faults = [r.get("page_faults_per_frame") for r in rs]
        faults = "n/a" if None in faults else f"{statistics.median(faults):.0f}"
        print(
            f"| {label} | {binary} | {rs[0]['vertices']:,} | "
            f"{', '.join(f'{t:.0f}' for t in ms('frame_median_s'))} ms | "
            f"{statistics.median(ms('frame_median_s')):.0f} ms | "
            f"{statistics.median(ms('floor_median_s')):.0f} ms | {faults} | "
            f"{statistics.median(r['load_s'] for r in rs):.2f} s |"
        )


if __name__ == "__main__":
    sys.exit(main())
