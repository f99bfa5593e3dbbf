#!/usr/bin/env bash
# docs/results.md, experiment 3b: the seed's Fig. 4 (FNEE against NEE at equal
# time) on the largest explosion this machine renders in memory: 1024^3 voxels
# in float (5.8 GiB of bricks), the thin scattering settings of
# scenes/explosion-large.json, via `ember converge`. Makes the VDB with
# scripts/bench-large-volume.sh's generator when it is missing (about a minute)
# and keeps the brick cache in out/large/cache-fig4 (7 GB).
# Usage: scripts/results-largest-explosion.sh [RES] [SIZE] [BUDGET_SECONDS] [REPEATS] [REFERENCE_SPP]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
res=${1:-1024}; size=${2:-64}; budget=${3:-60}; repeats=${4:-2}; ref=${5:-1024}
out=out/large
mkdir -p "$out"
vdb="$root/$out/explosion-$res.vdb"
[ -f "$vdb" ] || build/ember mkvol explosion --res "$res" "$vdb"
scene="$out/explosion-$res-scatter.json"
sed -e "s|\"explosion-256.vdb\"|\"$vdb\"|" scenes/explosion-large.json >"$scene"
export EMBER_CACHE_DIR="$root/$out/cache-fig4"
build/ember info "$scene" --cache on | grep -E "bricks:|brick table|loading|voxel pool"
/usr/bin/time -f "converge: %e s wall, peak %M KB" build/ember converge "$scene" --width "$size" --height "$size" \
  --techniques nee,fnee --budget "$budget" --repeats "$repeats" --reference-spp "$ref" --target-relmse 0.05 \
  --out "out/results/explosion-$res"
