#!/bin/bash
# Regenerates docs/images/figurine_*.png: front + side renders of built figurines (default person
# women's 38, thin and heavy, tall and short). Usage: bench/figurine/render_docs.sh [BUILD_DIR]
set -euo pipefail
cd "$(dirname "$0")/../.."
BIN="${1:-build-figurine}/apps/figurine"
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT
render() {  # name, build options...
  local name="$1"; shift
  "$BIN" build "$@" --out "$TMP/$name.glb" --quiet
  "$BIN" render "$TMP/$name.glb" --out "$TMP/${name}_front.png" --view front --width 480 --height 720 > /dev/null
  "$BIN" render "$TMP/$name.glb" --out "$TMP/${name}_side.png" --view side --width 480 --height 720 > /dev/null
  convert "$TMP/${name}_front.png" "$TMP/${name}_side.png" +append "docs/images/figurine_${name}.png"
  echo "docs/images/figurine_${name}.png"
}
mkdir -p docs/images
render default
render thin --size 34
render heavy --size 50
render tall --size 38 --set body_height=182
render short --size 38 --set body_height=152
render male_default --sex male
