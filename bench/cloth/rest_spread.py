#!/usr/bin/env python3
"""Summarises `bench_cloth --json --rotations K` (stdin): per scene, the frames to rest of each
rotated drop, their median and worst (never = the run's frame count + 1, shown as "never"), the
largest edge ratio over the drops and the mean CPU ms per frame."""
import json
import statistics
import sys

rows = json.load(sys.stdin)
frames = int(sys.argv[1]) if len(sys.argv) > 1 else 300
by = {}
for r in rows:
    by.setdefault(r["scene"], []).append(r)
print("| scene | drops | frames to rest per drop | median | worst | within 120 | max edge ratio (worst drop) | CPU ms/frame (mean) |")
print("|---|---|---|---|---|---|---|---|")
for scene, rs in by.items():
    rest = [r["frames_to_rest"] if r["frames_to_rest"] is not None else frames + 1 for r in rs]
    shown = ", ".join(str(v) if v <= frames else "never" for v in rest)
    med = statistics.median(rest)
    worst = max(rest)
    print("| {} | {} | {} | {} | {} | {} of {} | {:.3f} | {:.2f} |".format(
        scene, len(rs), shown, med if med <= frames else "never", worst if worst <= frames else "never",
        sum(1 for v in rest if v <= 120), len(rs), max(r["max_edge_ratio"] for r in rs),
        statistics.mean(r["cpu_ms_per_frame"] for r in rs)))
