#!/usr/bin/env bash
# Contact sheet of a clip on a pool figurine: CPU-skinned frames (anim_export, LBS) rendered
# with `figurine render`, tiled left to right with ImageMagick `montage`.
#   bench/animation/contact_sheet.sh ANIM_EXPORT FIGURINE POOL.glb CLIP|FILE.bvh OUT.png [FRAMES] [VIEW] [SECONDS]
# ANIM_EXPORT: a build's bench/animation/anim_export (FIGURINE_BUILD_BENCH=ON);
# FIGURINE: a build's figurine binary with the renderer (FIGURINE_BUILD_ENGINE=ON).
set -euo pipefail
export_bin=$1 figurine=$2 pool=$3 clip=$4 out=$5 frames=${6:-8} view=${7:-side} seconds=${8:-}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$export_bin" "$pool" "$clip" "$tmp" --frames "$frames" ${seconds:+--seconds "$seconds"} >/dev/null
for f in "$tmp"/frame_*.glb; do
  "$figurine" render "$f" --out "${f%.glb}.png" --view "$view" --width 240 --height 400 >/dev/null
done
montage "$tmp"/frame_*.png -tile "${frames}x1" -geometry +0+0 "$tmp/sheet.png"
mv "$tmp/sheet.png" "$out"
echo "$out"
