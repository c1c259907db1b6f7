#!/usr/bin/env python3
"""Formats `bench_cloth --json` output (stdin) as the markdown table of bench/README.md, with the
Bullet/figurine ratio of the single-thread times per scene."""
import json
import sys


def fmt(v, f="{:.2f}"):
    return "—" if v is None else f.format(v)


rows = json.load(sys.stdin)
print("| scene | solver | threads | particles | ms/frame (CPU) | CPU ms per moving frame (frames) | ms/frame wall, mean / p95 | "
      "wall ms per 1k particles | max edge ratio (frame) / last frame | mean strain | particles inside | deepest (mm) | "
      "frames to rest | failed |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
for r in rows:
    print("| {} | {} | {} | {} | {} | {} ({}) | {} / {} | {} | {} | {} | {} | {} | {} | {} |".format(
        r["scene"], r["solver"], r["threads"], r["particles"], fmt(r["cpu_ms_per_frame"]),
        fmt(r.get("cpu_ms_per_active_frame")), r.get("active_frames", "—"),
        fmt(r["ms_per_frame"]), fmt(r["ms_per_frame_p95"]), fmt(r["ms_per_1k_particles"], "{:.3f}"),
        "{} ({}) / {}".format(fmt(r["max_edge_ratio"], "{:.3f}"), r.get("max_edge_ratio_frame", "—"),
                              fmt(r.get("last_frame_max_edge_ratio"), "{:.3f}")),
        fmt(r["mean_strain"], "{:.4f}"),
        fmt(r["penetrating"], "{}"), fmt(r["max_penetration_mm"], "{:.1f}"),
        fmt(r["frames_to_rest"], "{}"), "yes" if r["failed"] else "no"))
print()
print("| scene | Bullet / figurine CPU time | Bullet / figurine wall time | max edge ratio figurine vs Bullet |")
print("|---|---|---|---|")
by = {}
for r in rows:
    if r["threads"] == 1:
        by.setdefault(r["scene"], {})[r["solver"]] = r
for scene, s in by.items():
    if "figurine" in s and "bullet" in s:
        f, b = s["figurine"], s["bullet"]
        print("| {} | {:.2f}× | {:.2f}× | {:.3f} vs {:.3f} |".format(
            scene, b["cpu_ms_per_frame"] / f["cpu_ms_per_frame"], b["ms_per_frame"] / f["ms_per_frame"],
            f["max_edge_ratio"], b["max_edge_ratio"]))
