#!/usr/bin/env bash
# Garment frame cost (issue 7, bench/README.md round 5): the 1 cm and 2 cm T-shirt on 1 and 2 threads,
# old (hinged seams) against new (seams bend) alternated in one run, then 10 vs 8 substeps.
# Usage: bench/garment/bench_frames.sh BUILD/bench/garment/bench_garment FIGURINE.glb
B=${1:?}; F=${2:?}
cat /proc/loadavg
for e in 1 2; do for t in 1 2; do
  "$B" "$F" --edge-cm $e --threads $t --garment tshirt --seam-bending off --seam-bending on --repeat 2 | tail -n +2
done; done
"$B" "$F" --edge-cm 1 --threads 2 --garment tshirt --substeps 10 --substeps 8 | tail -n +3
cat /proc/loadavg
