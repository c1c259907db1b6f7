#!/usr/bin/env bash
# The main job on the embedded default person (a woman of size 38): complete her measurements,
# build her individual figurine from the default pool and render it, then try on a T-shirt and a
# skirt of her size (38) and the same garments one size smaller (36), with fit reports and fit maps.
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
echo
# Virtual try-on (issue 7): 2 cm cloth edges (the drape's default); the T-shirt (layer 2) is draped over the skirt.
"$FIG" tryon --sex female --size 38 --garment tshirt:38 --garment skirt:38 --fit-map --edge-cm 2 \
  --out "$OUT/tryon_38"
"$FIG" tryon --sex female --size 38 --garment tshirt:36 --garment skirt:36 --fit-map --edge-cm 2 \
  --out "$OUT/tryon_36"
