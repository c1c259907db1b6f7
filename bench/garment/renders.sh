#!/usr/bin/env bash
# Regenerates docs/images/garment_*.png: each shipped garment draped on the default female
# (women's size 38, garments in 38) and male (default size, garments in the women's 46, the largest
# shipped) figurines, and the fit map on the woman: T-shirt 34 | 38 above skirt 36 | 38.
# Usage: bench/garment/renders.sh BUILD_DIR [EDGE_CM]   (BUILD_DIR with the engine)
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
for g in tshirt:34 tshirt:38 skirt:36 skirt:38; do
  "$fig" drape "$tmp/female.glb" --garment "$g" --edge-cm "$edge" --fit-map --render "$tmp/fm_${g/:/_}.png" --quiet
done
convert \( "$tmp/fm_tshirt_34.png" "$tmp/fm_tshirt_38.png" +append \) \
  \( "$tmp/fm_skirt_36.png" "$tmp/fm_skirt_38.png" +append \) -append -resize 50% \
  "$out/garment_fitmap_small_vs_38.png"
