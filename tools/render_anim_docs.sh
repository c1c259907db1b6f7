#!/usr/bin/env bash
# Contact sheets of the animation docs (docs/images/anim_render_*.png), rendered by
# `figurine render --clip ... --frames` (skinning on the GPU through the renderer's joint
# matrices; lavapipe on a CPU-only machine) and tiled left to right with ImageMagick `montage`.
#   bash tools/render_anim_docs.sh [BUILD_DIR] [OUT_DIR] [ANIMATED.glb]
# BUILD_DIR: a build with the engine (default build-animr); OUT_DIR default docs/images.
# FIGURINE_SHARED_DATA (default ../shared/data) gives the CMU walk 12_03.bvh. ANIMATED.glb: a
# `figurine animate ... --out` file (dressed walk, glTF animation in the file); its sheet is
# skipped when it is not given.
set -euo pipefail
build=${1:-build-animr}
out=${2:-docs/images}
animated=${3:-}
fig=$build/apps/figurine
shared=${FIGURINE_SHARED_DATA:-../shared/data}
bvh=$shared/mocap/cmu-via-makehuman-history/12_03.bvh
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

"$fig" build --sex female --size 38 --out "$tmp/female.glb" --quiet
"$fig" build --sex male --out "$tmp/male.glb" --quiet

# sheet NAME FIGURINE CLIP FRAMES FPS TIME VIEW [render flags...]
sheet() {
  local name=$1 glb=$2 clip=$3 frames=$4 fps=$5 time=$6 view=$7
  shift 7
  mkdir -p "$tmp/$name"
  "$fig" render "$glb" --clip "$clip" --time "$time" --frames "$frames" --fps "$fps" --view "$view" \
    --width 240 --height 400 --out "$tmp/$name/f.png" "$@" >/dev/null
  montage "$tmp/$name"/f_*.png -tile "${frames}x1" -geometry +0+0 "$tmp/$name.png"
  mv "$tmp/$name.png" "$out/anim_render_$name.png"
  echo "$out/anim_render_$name.png"
}

# One walk cycle (1.1 s) in 8 frames, in place, from the side; the same with root motion from
# three-quarter view (the camera frames the whole stride).
sheet walk_female "$tmp/female.glb" walk 8 7.2727 0 side --in-place
sheet walk_male "$tmp/male.glb" walk 8 7.2727 0 side --in-place
sheet walk_female_travel "$tmp/female.glb" walk 6 5.4545 0 three-quarter
# The CMU slow walk 12_03 retargeted onto both figurines: 1.6 s from 3 s on (past the T-pose).
if [[ -f "$bvh" ]]; then
  sheet cmu_12_03_female "$tmp/female.glb" "$bvh" 8 5 3 side --in-place
  sheet cmu_12_03_male "$tmp/male.glb" "$bvh" 8 5 3 side --in-place
else
  echo "skipped the CMU sheets: $bvh is missing (set FIGURINE_SHARED_DATA)" >&2
fi
if [[ -n "$animated" ]]; then
  sheet dressed_walk "$animated" walk 8 7.2727 0 side --in-place
fi
