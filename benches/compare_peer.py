#!/usr/bin/env python3
"""Runs `gouraud bench` and the OpenGL 3.3 peer (`gl33.py bench`) side by side, interleaved
(ours, peer, ours, peer, ...), and the turntable against the plain loop, then prints the
medians and ratios as the Markdown tables of docs/performance.md.

    python3 benches/compare_peer.py --gouraud target/release/gouraud \
        --peer /tmp/peers/gl33.py --rounds 5 --frames 30 \
        /tmp/peers/scenes/i_bench.toml /tmp/peers/scenes/c_full_smooth.toml

Each round runs every scene once with each renderer, so the noise of a shared machine hits
both. The medians are over the rounds of each run's own median.
"""
import argparse
import json
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile


def run_json(cmd):
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def turntable(gouraud, scene, frames, serial):
    out_dir = tempfile.mkdtemp(prefix="gouraud-tt-")
    try:
        cmd = [gouraud, "render", scene, "--turntable", str(frames), "-o",
               os.path.join(out_dir, "%04d.png")]
        if serial:
            cmd.append("--serial")
        err = subprocess.run(cmd, check=True, capture_output=True, text=True).stderr
        total = float(re.search(r"([0-9.]+) frames/s;", err).group(1))
        after = float(re.search(r"after setup [0-9.]+ s, ([0-9.]+) frames/s", err).group(1))
        return total, after
    finally:
        shutil.rmtree(out_dir, ignore_errors=True)


def med(values):
    return statistics.median(values)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("scenes", nargs="+")
    ap.add_argument("--gouraud", default="target/release/gouraud")
    ap.add_argument("--peer", default="/tmp/peers/gl33.py")
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--frames", type=int, default=30)
    ap.add_argument("--turntable-frames", type=int, default=120)
    ap.add_argument("--turntable-rounds", type=int, default=2)
    a = ap.parse_args()

    ours = {s: [] for s in a.scenes}
    peer = {s: [] for s in a.scenes}
    for r in range(a.rounds):
        for s in a.scenes:
            ours[s].append(run_json([a.gouraud, "bench", s, "--frames", str(a.frames), "--json"]))
            peer[s].append(run_json([sys.executable, a.peer, "bench", s, "--frames", str(a.frames)]))
        print(f"round {r + 1}/{a.rounds} done", file=sys.stderr)

    print("| scene | measure | gouraud | OpenGL 3.3 peer | ratio |")
    print("|---|---|---:|---:|---:|")
    for s in a.scenes:
        name = os.path.basename(s)
        o, p = ours[s], peer[s]
        ms = lambda v: f"{v * 1e3:.2f} ms"  # noqa: E731
        rows = [
            ("steady frame (median)", med([x["frame_median_s"] for x in o]),
             med([x["frame_median_s"] for x in p])),
            ("setup", med([x["setup_s"] for x in o]), med([x["setup_s"] for x in p])),
            ("first frame", med([x["first_frame_s"] for x in o]),
             med([x["first_frame_s"] for x in p])),
            ("setup + first frame", med([x["setup_s"] + x["first_frame_s"] for x in o]),
             med([x["setup_s"] + x["first_frame_s"] for x in p])),
            ("load (scene + meshes)", med([x["load_s"] for x in o]), med([x["load_s"] for x in p])),
        ]
        for label, ov, pv in rows:
            print(f"| {name} | {label} | {ms(ov)} | {ms(pv)} | {ov / pv:.2f} |")
    print()
    print("| scene | gouraud frame | GPU (timestamps) | floor (pass-through) | lit / floor | "
          "PNG encode | peak memory | triangles drawn of |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|")
    for s in a.scenes:
        o = ours[s]
        ratios = [x["frame_median_s"] / x["floor_median_s"] for x in o]
        print(f"| {os.path.basename(s)} | {med([x['frame_median_s'] for x in o]) * 1e3:.2f} ms "
              f"| {med([x['gpu_median_s'] for x in o]) * 1e3:.2f} ms "
              f"| {med([x['floor_median_s'] for x in o]) * 1e3:.2f} ms "
              f"| {med(ratios):.2f} (max {max(ratios):.2f}) "
              f"| {med([x['encode_s'] for x in o]) * 1e3:.1f} ms "
              f"| {med([x['peak_rss_bytes'] for x in o]) / 2**20:.1f} MiB "
              f"| {o[0]['drawn_triangles']} of {o[0]['triangles']} |")
    print()
    print(f"| scene | {a.turntable_frames}-frame turntable | plain loop (--serial) | batch | ratio |")
    print("|---|---|---:|---:|---:|")
    for s in a.scenes:
        serial, batch = [], []
        for _ in range(a.turntable_rounds):
            serial.append(turntable(a.gouraud, s, a.turntable_frames, True))
            batch.append(turntable(a.gouraud, s, a.turntable_frames, False))
        for k, label in [(0, "frames/s, whole command"), (1, "frames/s after setup")]:
            sv, bv = med([x[k] for x in serial]), med([x[k] for x in batch])
            print(f"| {os.path.basename(s)} | {label} | {sv:.2f} | {bv:.2f} | {bv / sv:.2f} |")


if __name__ == "__main__":
    main()
