#!/usr/bin/env bash
# Writes the volumes the scenes in scenes/ reference (generated, not committed;
# regenerated every time so they follow the generator in src/volume/procedural.cpp).
set -euo pipefail
cd "$(dirname "$0")/.."
build/ember mkvol explosion scenes/explosion.vdb --res 128 >/dev/null
build/ember mkvol box scenes/box.vdb --size 32 --voxel-size 0.03125 >/dev/null
