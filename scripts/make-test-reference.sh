#!/usr/bin/env bash
# Regenerates tests/data/explosion_64.exr, the reference of the image-comparison
# test: the default scene at 64x64, 16384 spp, with per-pixel standard errors. Run after
# a deliberate change of the scene, the volume generator or the estimators, and
# commit the result saying why.
set -euo pipefail
cd "$(dirname "$0")/.."
mkdir -p build/test-scenes
build/ember mkvol explosion build/test-scenes/explosion.vdb >/dev/null
cp scenes/explosion.json build/test-scenes/
build/ember render build/test-scenes/explosion.json -o tests/data/explosion_64.exr \
  --width 64 --height 64 --spp 16384 --seed 12345 --estimator line --error-channels --no-preview --quiet
