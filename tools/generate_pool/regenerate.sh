#!/usr/bin/env bash
# Regenerates the committed default pools (assets/pools/*.glb) and, when the figurine binary was
# built with the engine, the documentation renders (docs/images/pool_<sex>_<member>.png: front,
# side, back and three-quarter views side by side).
#   tools/generate_pool/regenerate.sh [BUILD_DIR]      (default build-pool)
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
BUILD="${1:-build-pool}"
cd "$ROOT"
cmake --build "$BUILD" -j"${FIGURINE_JOBS:-2}" --target generate_pool figurine
for sex in female male; do
  "$BUILD/tools/generate_pool/generate_pool" --sex "$sex" --out "assets/pools/$sex.glb"
done
if "$BUILD/apps/figurine" render --help >/dev/null 2>&1; then
  mkdir -p docs/images
  tmp="$(mktemp -d)"
  trap 'rm -rf "$tmp"' EXIT
  for sex in female male; do
    for member in thin average thick; do
      morph=()
      [ "$member" != average ] && morph=(--morph "$member=1")
      for view in front side back three-quarter; do
        "$BUILD/apps/figurine" render "assets/pools/$sex.glb" --view "$view" --width 240 --height 400 \
          "${morph[@]}" --out "$tmp/$view.png" >/dev/null
      done
      convert "$tmp/front.png" "$tmp/side.png" "$tmp/back.png" "$tmp/three-quarter.png" +append \
        -strip "docs/images/pool_${sex}_${member}.png"
    done
  done
  echo "wrote docs/images/pool_*.png"
fi
