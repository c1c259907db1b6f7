#!/usr/bin/env bash
# Contact sheet of a clip on a pool figurine: CPU-skinned frames (anim_export) rendered with
# `figurine render --view side`, tiled with ImageMagick.
#   bench/animation/contact_sheet.sh BUILD_DIR POOL.glb CLIP OUT.png [FRAMES] [VIEW]
# BUILD_DIR must hold bench/animation/anim_export (FIGURINE_BUILD_BENCH=ON) and
# apps/figurine/figurine (FIGURINE_BUILD_ENGINE=ON).
set -euo pipefail
build=$1 pool=$2 clip=$3 out=$4 frames=${5:-8} view=${6:-side}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$build/bench/animation/anim_export" "$pool" "$clip" "$tmp" --frames "$frames" >/dev/null
for f in "$tmp"/frame_*.glb; do
  "$build/apps/figurine/figurine" render "$f" --out "${f%.glb}.png" --view "$view" \
    --width 320 --height 480 --msaa 4
done
montage "$tmp"/frame_*.png -tile "${frames}x1" -geometry +0+0 "$tmp/sheet.png"
mv "$tmp/sheet.png" "$out"
echo "$out"
