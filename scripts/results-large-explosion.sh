#!/usr/bin/env bash
# docs/results.md, experiment 3: FNEE against NEE at equal time on a large
# explosion (256^3 voxels, generated here: scenes/explosion-256.vdb), via
# `ember converge`; the summary's spp at equal time also gives FNEE's time per
# sample relative to NEE.
# Usage: scripts/results-large-explosion.sh [SIZE] [BUDGET_SECONDS] [REPEATS] [REFERENCE_SPP]
set -euo pipefail
cd "$(dirname "$0")/.."
size=${1:-64}; budget=${2:-20}; repeats=${3:-2}; ref=${4:-1024}
[ -f scenes/explosion-256.vdb ] || build/ember mkvol explosion scenes/explosion-256.vdb --res 256 >/dev/null
build/ember converge scenes/explosion-large.json --width "$size" --height "$size" --techniques nee,fnee \
  --budget "$budget" --repeats "$repeats" --reference-spp "$ref" --target-relmse 0.05 --out out/results/explosion-large
