#!/usr/bin/env bash
# Profile of a draped garment's settled frames only (the sewing and anchoring frames excluded):
#   bench/cloth/profile_garment.sh BUILD [OUT.data] [bench_garment_frames args...]
# runs BUILD/bench/cloth/bench_garment_frames under `perf record -g`, enabled by the program
# from the first timed frame to the last (FIGURINE_PERF_CTL), then prints the flat profile.
set -euo pipefail
B="${1:?usage: profile_garment.sh BUILD [OUT.data] [args...]}"
OUT="${2:-/tmp/garment_frames.perf.data}"
shift $(( $# >= 2 ? 2 : 1 ))
FIFO="$(mktemp -u /tmp/perf_ctl.XXXXXX)"
mkfifo "$FIFO"
trap 'rm -f "$FIFO"' EXIT
FIGURINE_PERF_CTL="$FIFO" perf record -g -D -1 --control "fifo:$FIFO" -o "$OUT" \
  "$B/bench/cloth/bench_garment_frames" "$@"
perf report -i "$OUT" --no-children --percent-limit 0.7 --stdio 2>/dev/null | grep -E '^ +[0-9]'
