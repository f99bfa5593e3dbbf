#!/usr/bin/env bash
# Benchmark (not a test): error and speed of every segment estimator on the
# explosion scenes. For each scene a line-estimator reference at REF_SPP is
# rendered, then each estimator at SPP; prints one row per run: scene,
# estimator, seconds, samples/s, steps/sample, RMSE, relMSE, and efficiency
# 1/(relMSE * seconds). Usage: scripts/benchmark-estimators.sh [SIZE] [SPP] [REF_SPP]
set -euo pipefail
cd "$(dirname "$0")/.."
size=${1:-48}; spp=${2:-256}; ref_spp=${3:-8192}
out=out/bench; mkdir -p "$out"
bash scripts/make-scenes.sh
printf '%-18s %-20s %8s %10s %8s %10s %10s %10s\n' scene estimator seconds Msamples/s steps/sample RMSE relMSE efficiency
for scene in explosion-thin explosion explosion-dense; do
  ref=$out/$scene-ref.exr
  if [ ! -f "$ref" ]; then
    build/ember render scenes/$scene.json -o "$ref" --width "$size" --height "$size" --spp "$ref_spp" \
      --estimator line --seed 999 --quiet --no-preview 2>/dev/null
  fi
  for est in point line "combined --combined-weight majorant" "combined --combined-weight local" "combined --combined-weight residual"; do
    name=$(echo "$est" | sed 's/ --combined-weight /\//')
    img=$out/$scene-$(echo "$name" | tr '/' '-').exr
    build/ember render scenes/$scene.json -o "$img" --width "$size" --height "$size" --spp "$spp" \
      --estimator $est --seed 1 --quiet --no-preview --stats-json "$img.json" 2>/dev/null
    secs=$(python3 -c "import json;print(json.load(open('$img.json'))['seconds'])")
    sps=$(python3 -c "import json;print(json.load(open('$img.json'))['samples_per_second']/1e6)")
    steps=$(python3 -c "import json;print(json.load(open('$img.json'))['steps_per_sample'])")
    read -r rmse rel < <(build/ember compare "$img" "$ref" | awk '/^RMSE/{r=$2} /^relMSE/{m=$2} END{print r, m}')
    eff=$(python3 -c "print(1.0/($rel*$secs))")
    printf '%-18s %-20s %8.2f %10.3f %8.1f %10.4g %10.4g %10.4g\n' "$scene" "$name" "$secs" "$sps" "$steps" "$rmse" "$rel" "$eff"
  done
done
