#!/usr/bin/env bash
# Large-volume benchmark (issue 15): an explosion of RES^3 voxels, rendered
# with the default scene's camera and settings, first with no brick cache
# (the render builds it) and then from the cache; against the default 128^3
# explosion at the same film and spp. Prints load time, peak RSS and samples/s.
#   scripts/bench-large-volume.sh RES [STORAGE] [SPP] [SIZE]
# Files go to out/large/ (the VDB, the scene, the brick cache, the images).
set -euo pipefail
res=${1:?usage: bench-large-volume.sh RES [STORAGE] [SPP] [SIZE]}
storage=${2:-float}
spp=${3:-8}
size=${4:-256}
root=$(cd "$(dirname "$0")/.." && pwd)
ember="$root/build/ember"
out="$root/out/large"
mkdir -p "$out"
vdb="$out/explosion-$res.vdb"
if [ ! -f "$vdb" ]; then
  /usr/bin/time -f "mkvol: %e s, peak %M KB" "$ember" mkvol explosion --res "$res" "$vdb"
fi
ls -la "$vdb"
scene="$out/explosion-$res-$storage.json"
sed -e "s|\"explosion.vdb\"|\"$vdb\"|" -e "s|\"storage\": \"float\"|\"storage\": \"$storage\"|" "$root/scenes/explosion.json" >"$scene"
rm -rf "$out/cache-$res-$storage"
run() {  # name, scene, extra args
  local name=$1 s=$2
  shift 2
  /usr/bin/time -f "%e %M" -o "$out/$name.time" "$ember" render "$s" -o "$out/$name.exr" --spp "$spp" --width "$size" \
    --height "$size" --no-preview --quiet --stats-json "$out/$name.json" "$@"
  read -r wall rss <"$out/$name.time"
  python3 - "$out/$name.json" "$name" "$wall" "$rss" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
print(f"{sys.argv[2]:>22}: wall {float(sys.argv[3]):7.2f} s, load {j['load_seconds']:7.2f} s, render {j['seconds']:7.2f} s, "
      f"{j['samples_per_second'] / 1e6:.4f} Msamples/s, peak RSS {int(sys.argv[4]) / 1024:8.0f} MiB, cache {j['brick_cache']}")
PY
}
run "default-128" "$root/scenes/explosion.json" --cache off
run "$res-$storage-build" "$scene" --cache on --cache-dir "$out/cache-$res-$storage"
run "$res-$storage-cached" "$scene" --cache on --cache-dir "$out/cache-$res-$storage"
ls -la "$out/cache-$res-$storage"
