#!/usr/bin/env bash
# Frames to rest of every shipped garment (issue 7, bench/README.md garment round 6): T-shirt,
# skirt, shorts and dress on the default female figurine (women's 38, garments in 38) and the
# default male (garments in the women's 46, the largest shipped) at 1, 2 and 3 cm edges, one
# solver thread, with fit_check's verdicts and penetration (exact, mm inside the body).
# Usage: bench/garment/rest_table.sh BUILD_DIR   (BUILD_DIR with -DFIGURINE_BUILD_BENCH=ON)
set -euo pipefail
build=${1:?usage: rest_table.sh BUILD_DIR}
fig="$build/apps/figurine"
check="$build/bench/garment/fit_check"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$fig" build --sex female --size 38 --out "$tmp/female.glb" --quiet
"$fig" build --sex male --out "$tmp/male.glb" --quiet
cat /proc/loadavg
for e in 1 2 3; do
  "$check" "$tmp/female.glb" --edge-cm "$e" --threads 1 tshirt:38 skirt:38 shorts:38 dress:38 | tail -n +2 | sed "s/^/female ${e} cm  /"
  "$check" "$tmp/male.glb" --edge-cm "$e" --threads 1 tshirt:46 skirt:46 shorts:46 dress:46 | tail -n +2 | sed "s/^/male   ${e} cm  /"
done
cat /proc/loadavg
