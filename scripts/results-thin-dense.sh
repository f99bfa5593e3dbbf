#!/usr/bin/env bash
# docs/results.md, experiment 2 (supplemental Fig. 3): nee-rr, nee and fnee at
# equal time on the thin and dense scattering explosions, via `ember converge`.
# Usage: scripts/results-thin-dense.sh [SIZE] [BUDGET_SECONDS] [REPEATS] [REFERENCE_SPP]
set -euo pipefail
cd "$(dirname "$0")/.."
size=${1:-48}; budget=${2:-8}; repeats=${3:-3}; ref=${4:-2048}
bash scripts/make-scenes.sh
for scene in explosion-scatter-thin explosion-scatter-dense; do
  build/ember converge scenes/$scene.json --width "$size" --height "$size" --techniques nee-rr,nee,fnee \
    --budget "$budget" --repeats "$repeats" --reference-spp "$ref" --target-relmse 0.05 --out out/results/$scene
done
