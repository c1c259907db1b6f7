#!/usr/bin/env bash
# The rest and stretch figures of issue 6 in one run (seventh session): drape64 over 12 rotated
# drops with the defaults and with the per-particle hold at 0.05 and 0.1 m/s, and drape128 over
# 6 drops with the defaults and with the per-substep strain limit max_stretch = 0.08.
# Usage: bench/cloth/rest_stretch.sh BUILD_DIR   (a Release build with -DFIGURINE_BUILD_BENCH=ON)
set -euo pipefail
BENCH="$1/bench/cloth/bench_cloth"
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
run() {  # label, environment assignments..., then -- and the bench arguments
  local label="$1"; shift
  local envs=()
  while [ "$1" != "--" ]; do envs+=("$1"); shift; done
  shift
  echo "## $label (load $(cut -d' ' -f1-3 /proc/loadavg))"
  local out
  out="$(env "${envs[@]}" "$BENCH" --json "$@" 2>/dev/null)"
  echo "$out" | python3 "$HERE/rest_spread.py"
  echo "$out" | python3 -c '
import json, sys
rs = json.load(sys.stdin)
print("per drop: max edge ratio", [round(r["max_edge_ratio"], 3) for r in rs])
print("per drop: moving frames", [r["active_frames"] for r in rs],
      "| mean height of the last frame (mm)", [round(1000 * r["final_mean_y_m"], 1) for r in rs])
print("deepest inside the sphere (mm):", max(r["max_penetration_mm"] or 0 for r in rs))'
  echo
}
run "drape64, defaults" X=0 -- --rotations 12 --scene drape64
run "drape64, hold 0.05 m/s" FIGURINE_BENCH_HOLD_SPEED=0.05 -- --rotations 12 --scene drape64
run "drape64, hold 0.1 m/s" FIGURINE_BENCH_HOLD_SPEED=0.1 -- --rotations 12 --scene drape64
run "drape128, defaults" X=0 -- --rotations 6 --scene drape128
run "drape128, max_stretch 0.08" FIGURINE_BENCH_MAX_STRETCH=0.08 -- --rotations 6 --scene drape128
