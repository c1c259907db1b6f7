#!/usr/bin/env bash
# Dressed walk contact sheets for docs/images (issue 8): one 1.1 s walk cycle at 10 fps, garments
# draped at rest at 3 cm and simulated on the moving body (`figurine animate --frames`), three-
# quarter view, 300 x 400 cells tiled 6 x 2 with ImageMagick `montage`.
#   bench/animation/dressed_walk_sheets.sh FIGURINE_BINARY [female|male|both]
# FIGURINE_BINARY: a build's apps/figurine with the renderer (FIGURINE_BUILD_ENGINE=ON).
set -euo pipefail
bin=$1 which=${2:-both}
root=$(cd "$(dirname "$0")/../.." && pwd)
sheet() {  # POOL OUT GARMENT...
  local pool=$1 out=$2
  shift 2
  local tmp
  tmp=$(mktemp -d)
  local args=()
  for g in "$@"; do args+=(--garment "$g"); done
  "$bin" animate "$root/assets/pools/$pool.glb" --clip walk "${args[@]}" --seconds 1.1 --fps 10 --edge-cm 3 \
    --frames "$tmp/frames" --report "$tmp/report.json" --view three-quarter --width 300 --height 400 --quiet
  montage "$tmp"/frames/frame_00*.png -tile 6x2 -geometry +0+0 "$tmp/sheet.png"
  mv "$tmp/sheet.png" "$root/docs/images/$out"
  cat "$tmp/report.json"
  rm -rf "$tmp"
}
if [[ $which == female || $which == both ]]; then sheet female anim_dressed_walk_female.png tshirt:38 skirt:38; fi
if [[ $which == male || $which == both ]]; then sheet male anim_dressed_walk_male.png tshirt:46 shorts:46; fi
