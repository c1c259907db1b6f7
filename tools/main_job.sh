#!/usr/bin/env bash
# The main job on the embedded default person (women's size 38). Later issues extend it to build,
# dress and render the figurine. Usage: tools/main_job.sh BUILD_DIR
set -euo pipefail
BUILD="$1"
OUT="${FIGURINE_OUT:-$(dirname "$BUILD")/../out}"
mkdir -p "$OUT"
OUT="$(cd "$OUT" && pwd)"
"$BUILD/apps/figurine" fill --sex female --size 38
