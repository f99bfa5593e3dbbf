#!/usr/bin/env bash
# Writes the volumes the scenes in scenes/ reference (they are generated, not committed).
set -euo pipefail
cd "$(dirname "$0")/.."
[ -f scenes/explosion.vdb ] || build/ember mkvol explosion scenes/explosion.vdb --res 128
[ -f scenes/box.vdb ] || build/ember mkvol box scenes/box.vdb --size 32 --voxel-size 0.03125
