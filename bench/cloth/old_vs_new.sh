#!/usr/bin/env bash
# Old cloth solver against the working tree's, in the same run, with everything else equal:
#   bench/cloth/old_vs_new.sh OLD_COMMIT [ROUNDS] [SCRATCH_DIR]
# builds two scratch trees from main's HEAD (engine off, bench on) in SCRATCH_DIR (default
# /tmp/cloth_old_vs_new): A with cloth/ from OLD_COMMIT, B with the working tree's cloth/ (both
# with the working tree's bench/cloth), then runs, alternated A/B, ROUNDS times (default 2):
# the T-shirt drape at 1 cm (bench_garment, 1 and 2 threads: settle-phase CPU and wall ms per
# frame) and the body-mesh scenes of bench_cloth (drape64_mesh static, drape64_skinned moving).
# A rebuild after a cloth change only recompiles cloth and relinks.
set -euo pipefail
OLD="${1:?usage: old_vs_new.sh OLD_COMMIT [ROUNDS] [SCRATCH_DIR]}"
ROUNDS="${2:-2}"
DIR="${3:-/tmp/cloth_old_vs_new}"
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
cd "$ROOT"
git rev-parse --verify "$OLD^{commit}" > /dev/null
mkdir -p "$DIR"
sync_tree() {  # sync_tree FROM TO: copy changed files only (keeps the build's timestamps valid)
  python3 - "$1" "$2" <<'EOF'
import filecmp, os, shutil, sys
src, dst = sys.argv[1], sys.argv[2]
seen = set()
for root, _, files in os.walk(src):
    rel = os.path.relpath(root, src)
    os.makedirs(os.path.join(dst, rel), exist_ok=True)
    for f in files:
        a, b = os.path.join(root, f), os.path.join(dst, rel, f)
        seen.add(os.path.normpath(os.path.join(rel, f)))
        if not os.path.exists(b) or not filecmp.cmp(a, b, shallow=False):
            shutil.copy(a, b)
for root, _, files in os.walk(dst):
    rel = os.path.relpath(root, dst)
    for f in files:
        if os.path.normpath(os.path.join(rel, f)) not in seen:
            os.remove(os.path.join(root, f))
EOF
}
for T in A B; do
  rm -rf "$DIR/$T/new"
  mkdir -p "$DIR/$T/new"
  git archive HEAD | tar -x -C "$DIR/$T/new"
  rm -rf "$DIR/$T/new/cloth" "$DIR/$T/new/bench/cloth"
  cp -r bench/cloth "$DIR/$T/new/bench/cloth"
done
git archive "$OLD" cloth | tar -x -C "$DIR/A/new"
cp -r cloth "$DIR/B/new/cloth"
for T in A B; do
  sync_tree "$DIR/$T/new" "$DIR/$T/src"
  cmake -S "$DIR/$T/src" -B "$DIR/$T/build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
    -DFIGURINE_BUILD_ENGINE=OFF -DFIGURINE_BUILD_TESTS=OFF -DFIGURINE_BUILD_BENCH=ON > "$DIR/$T/cfg.log"
  cmake --build "$DIR/$T/build" -j2 --target bench_garment bench_cloth > "$DIR/$T/build.log" ||
    { tail -20 "$DIR/$T/build.log"; exit 1; }
done
echo "A = cloth at $(git rev-parse --short "$OLD"), B = working tree; rest at HEAD $(git rev-parse --short HEAD); load $(cut -d' ' -f1-3 /proc/loadavg)"
for r in $(seq "$ROUNDS"); do
  for th in 1 2; do
    for T in A B; do
      # columns by their header names (bench_garment's table gains columns over time)
      "$DIR/$T/build/bench/garment/bench_garment" --edge-cm 1 --garment tshirt --threads "$th" 2>&1 | tail -2 |
        awk -v t="$T" -v th="$th" 'NR == 1 { for (i = 1; i <= NF; ++i) c[$i] = i; next }
          { print t, "tshirt 1cm threads", th, "particles", $c["particles"], "frames", $c["frames"],
                  "rest", $c["rest"], "wall_s", $c["wall_s"], "cpu_s", $c["cpu_s"],
                  "settle_wall_ms/frame", $c["ms/frame"], "settle_cpu_ms/frame", $c["cpu_ms/f"],
                  "max_pen_mm", $c["max_pen_mm"], "drift_m_s", $c["drift_m_s"] }'
    done
  done
  for sc in drape64_mesh drape64_skinned; do
    for T in A B; do
      "$DIR/$T/build/bench/cloth/bench_cloth" --json --solver figurine --scene "$sc" 2>/dev/null | T="$T" python3 -c '
import json, os, sys
for r in json.load(sys.stdin):
    print(os.environ["T"], r["scene"], "cpu_ms/frame %.2f" % r["cpu_ms_per_frame"], "wall %.2f" % r["ms_per_frame"],
          "max_edge_ratio %.4f" % r["max_edge_ratio"], "inside", r["penetrating"], "rest", r["frames_to_rest"])'
    done
  done
done
echo "load $(cut -d' ' -f1-3 /proc/loadavg)"
