#!/usr/bin/env bash
# Writes the volumes the scenes in scenes/ reference (generated, not committed;
# regenerated every time so they follow the generator in src/volume/vdb/procedural.cpp).
set -euo pipefail
cd "$(dirname "$0")/.."
build/ember mkvol explosion scenes/explosion.vdb --res 128 >/dev/null
# The same explosion as Blender's fluid cache writes it, for scenes/explosion-blender*.json.
build/ember mkvol explosion scenes/explosion-blender.vdb --res 128 --as blender >/dev/null
build/ember mkvol box scenes/box.vdb --size 32 --voxel-size 0.03125 >/dev/null
# A sky for scenes/explosion-sky.json: a lat-long gradient (ground below the
# horizon) with a small sun, made by OpenImageIO's oiiotool.
oiiotool --pattern constant:color=400,360,300 12x12 3 \
  --pattern fill:top=0.55,0.7,1.0:bottom=0.12,0.1,0.08 1024x512 3 --paste +700+150 \
  -d half -o scenes/sky.exr
