#!/usr/bin/env bash
# The main job on the embedded default person (a woman of size 38): complete her measurements,
# build her individual figurine from the default pool, and render it.
# Usage: tools/main_job.sh BUILD_DIR   (outputs go to $FIGURINE_OUT, default ./out)
set -euo pipefail
BUILD="$(cd "$1" && pwd)"
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
OUT="${FIGURINE_OUT:-$ROOT/out}"
mkdir -p "$OUT"
OUT="$(cd "$OUT" && pwd)"
FIG="$BUILD/apps/figurine"

"$FIG" fill --sex female --size 38
echo
"$FIG" build --sex female --size 38 --out "$OUT/figurine.glb" --report "$OUT/figurine_report.json"
"$FIG" render "$OUT/figurine.glb" --out "$OUT/figurine_front.png" --view front
"$FIG" render "$OUT/figurine.glb" --out "$OUT/figurine_three_quarter.png" --view three-quarter --planes
