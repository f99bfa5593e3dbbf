#!/usr/bin/env bash
# Benchmark (not a test): render time of the kernel variants (wavefront,
# compacted wavefront, megakernel) on the scattering scenes, interleaved
# REPS times so machine noise hits all variants alike; prints the median
# seconds per variant and its ratio to the wavefront. Images are identical.
# Usage: scripts/benchmark-kernels.sh [SPP] [REPS] [SIZE]
set -euo pipefail
cd "$(dirname "$0")/.."
spp=${1:-4}; reps=${2:-5}; size=${3:-256}
out=out/bench-kernels; mkdir -p "$out"
bash scripts/make-scenes.sh
kernels="wavefront compacted megakernel"
printf '%-26s %-10s %8s %8s\n' scene kernel median_s ratio
for scene in explosion-scatter-thin explosion-scatter-dense explosion-sky; do
  : > "$out/$scene.txt"
  for rep in $(seq "$reps"); do
    for k in $kernels; do
      build/ember render scenes/$scene.json -o "$out/img.exr" --spp "$spp" --width "$size" --height "$size" \
        --kernel "$k" --quiet --no-preview --stats-json "$out/s.json" 2>/dev/null
      python3 -c "import json;print('$k', json.load(open('$out/s.json'))['seconds'])" >> "$out/$scene.txt"
    done
  done
  python3 - "$out/$scene.txt" "$scene" <<'PY'
import sys, statistics
rows = [l.split() for l in open(sys.argv[1])]
med = {k: statistics.median(float(s) for kk, s in rows if kk == k) for k in dict.fromkeys(r[0] for r in rows)}
for k, m in med.items():
    print(f"{sys.argv[2]:<26} {k:<10} {m:8.2f} {med['wavefront'] / m:8.2f}")
PY
done
