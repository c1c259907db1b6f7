#!/usr/bin/env bash
# Two built cloth solvers alternated in one run (A = old, B = new; each a build directory
# configured with -DFIGURINE_BUILD_BENCH=ON, e.g. the scratch trees of old_vs_new.sh):
#   bench/cloth/ab_runs.sh BUILD_A BUILD_B [ROUNDS]
# per round, A then B: the T-shirt at 1 cm on 1 and 2 threads over 60 settled frames
# (bench_garment_frames: CPU and wall ms per frame, position hash: equal hashes = same bits), and
# bench_cloth's drape64, drape128, hang64, hang128 (single thread, our solver). Load before/after.
set -euo pipefail
A="${1:?usage: ab_runs.sh BUILD_A BUILD_B [ROUNDS]}"
B="${2:?usage: ab_runs.sh BUILD_A BUILD_B [ROUNDS]}"
ROUNDS="${3:-2}"
echo "A = $A, B = $B; load $(cut -d' ' -f1-3 /proc/loadavg)"
for r in $(seq "$ROUNDS"); do
  for th in 1 2; do
    for T in A B; do
      D=$([ "$T" = A ] && echo "$A" || echo "$B")
      echo "$T $("$D/bench/cloth/bench_garment_frames" --threads "$th" | cut -d' ' -f1-2,7-8,13-)"
    done
  done
  for T in A B; do
    D=$([ "$T" = A ] && echo "$A" || echo "$B")
    "$D/bench/cloth/bench_cloth" --json --solver figurine 2>/dev/null | T="$T" python3 -c '
import json, os, sys
for r in json.load(sys.stdin):
    if r["scene"] in ("drape64", "drape128", "hang64", "hang128"):
        print(os.environ["T"], r["scene"], "wall_ms/frame %.3f" % r["ms_per_frame"], "cpu %.3f" % r["cpu_ms_per_frame"],
              "max_edge_ratio %.6f" % r["max_edge_ratio"], "mean_strain %.8f" % r["mean_strain"],
              "inside", r["penetrating"], "rest", r["frames_to_rest"])'
  done
done
echo "load $(cut -d' ' -f1-3 /proc/loadavg)"
