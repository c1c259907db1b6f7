#!/usr/bin/env bash
# Regenerates docs/images/cloth_drape64.png and cloth_drape_figurine.png from a build folder
# that has cloth_demo and the figurine command (engine on):  tools/cloth_demo/regenerate.sh build-cloth
set -euo pipefail
BUILD="${1:?usage: regenerate.sh BUILD_DIR}"
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT
"$BUILD/tools/cloth_demo/cloth_demo" --scene sphere --out "$TMP/drape64.glb" --frames 180
"$BUILD/tools/cloth_demo/cloth_demo" --scene figurine --pool "$ROOT/assets/pools/female.glb" \
  --out "$TMP/drape_figurine.glb" --frames 150
"$BUILD/apps/figurine" render "$TMP/drape64.glb" --out "$ROOT/docs/images/cloth_drape64.png" --view three-quarter
"$BUILD/apps/figurine" render "$TMP/drape_figurine.glb" --out "$ROOT/docs/images/cloth_drape_figurine.png" --view three-quarter
