#!/usr/bin/env bash
# Benchmark (not a test): the scattering techniques at equal time on the
# scattering explosion scenes. For each scene an fnee reference at REF_SPP is
# rendered once, then each technique for SECONDS; prints scene, technique,
# spp reached, Msamples/s, relMSE, and efficiency 1/(relMSE * seconds).
# Usage: scripts/benchmark-techniques.sh [SIZE] [SECONDS] [REF_SPP]
set -euo pipefail
cd "$(dirname "$0")/.."
size=${1:-32}; secs=${2:-6}; ref_spp=${3:-2048}
out=out/bench-techniques; mkdir -p "$out"
bash scripts/make-scenes.sh
printf '%-24s %-14s %6s %10s %10s %10s\n' scene technique spp Msamples/s relMSE efficiency
for scene in explosion-scatter-thin explosion-scatter-dense; do
  ref=$out/$scene-ref.exr
  if [ ! -f "$ref" ]; then
    build/ember render scenes/$scene.json -o "$ref" --width "$size" --height "$size" --spp "$ref_spp" \
      --technique fnee --seed 999 --quiet --no-preview 2>/dev/null
  fi
  for tech in pt nee nee-rr fnee fnee-connected; do
    img=$out/$scene-$tech.exr
    build/ember render scenes/$scene.json -o "$img" --width "$size" --height "$size" --spp 1000000 --time "$secs" \
      --technique $tech --seed 1 --quiet --no-preview --stats-json "$img.json" 2>/dev/null
    read -r spp sps s < <(python3 -c "import json;d=json.load(open('$img.json'));print(d['spp'], d['samples_per_second']/1e6, d['seconds'])")
    rel=$(build/ember compare "$img" "$ref" | awk '/^relMSE/{print $2}')
    eff=$(python3 -c "print(1.0/($rel*$s))")
    printf '%-24s %-14s %6d %10.4f %10.4g %10.4g\n' "$scene" "$tech" "$spp" "$sps" "$rel" "$eff"
  done
done
