#!/usr/bin/env bash
# Regenerates docs/images/garment_*.png: each shipped garment draped on the default female
# (women's size 38, garments in 38) and male (default size, garments in the women's 46, the largest
# shipped) figurines, and the fit map of skirt + T-shirt 38 beside skirt 36 + T-shirt 34 on the
# woman. Usage: bench/garment/renders.sh BUILD_DIR [EDGE_CM]   (BUILD_DIR with the engine)
set -euo pipefail
build=${1:?usage: renders.sh BUILD_DIR [EDGE_CM]}
edge=${2:-2}
fig="$build/apps/figurine"
out=docs/images
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$fig" build --sex female --size 38 --out "$tmp/female.glb" --quiet
"$fig" build --sex male --out "$tmp/male.glb" --quiet
for g in tshirt skirt shorts dress; do
  "$fig" drape "$tmp/female.glb" --garment "$g:38" --edge-cm "$edge" --render "$out/garment_${g}_female.png"
  "$fig" drape "$tmp/male.glb" --garment "$g:46" --edge-cm "$edge" --render "$out/garment_${g}_male.png"
done
"$fig" drape "$tmp/female.glb" --garment skirt:38 --garment tshirt:38 --edge-cm "$edge" --fit-map \
  --render "$tmp/fit38.png" --report "$tmp/fit38.json"
"$fig" drape "$tmp/female.glb" --garment skirt:36 --garment tshirt:34 --edge-cm "$edge" --fit-map \
  --render "$tmp/fit_small.png" --report "$tmp/fit_small.json"
convert "$tmp/fit_small.png" "$tmp/fit38.png" +append "$out/garment_fitmap_small_vs_38.png"
cp "$tmp/fit38.json" "$tmp/fit_small.json" "${FIT_JSON_DIR:-$tmp}/" 2>/dev/null || true
