#!/usr/bin/env bash
# Large-volume benchmark (issue 15): an explosion of RES^3 voxels, rendered
# with the default scene's camera and settings, first with no brick cache
# (the render builds it) and then from the cache; against the default 128^3
# explosion at the same film and spp. Prints load time, peak RSS (with and
# without the mapped cache's pages) and samples/s.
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
  # Peak RSS (VmHWM) counts the mapped cache's resident pages, which are
  # file-backed and reclaimable; peak RssAnon, sampled every 20 ms, is the
  # process's own memory (grids, slabs, the table, lavapipe's buffers).
  python3 - "$out/$name" "$name" "$ember" render "$s" -o "$out/$name.exr" --spp "$spp" --width "$size" \
    --height "$size" --no-preview --quiet --stats-json "$out/$name.json" "$@" <<'PY'
import json, subprocess, sys, time
base, name, cmd = sys.argv[1], sys.argv[2], sys.argv[3:]
t0 = time.monotonic()
p = subprocess.Popen(cmd)
anon = hwm = 0
while p.poll() is None:
    try:
        for line in open(f"/proc/{p.pid}/status"):
            if line.startswith("RssAnon:"): anon = max(anon, int(line.split()[1]))
            if line.startswith("VmHWM:"): hwm = max(hwm, int(line.split()[1]))
    except OSError:
        pass
    time.sleep(0.02)
wall = time.monotonic() - t0
if p.returncode != 0: sys.exit(f"{name}: exit {p.returncode}")
j = json.load(open(base + ".json"))
print(f"{name:>22}: wall {wall:7.2f} s, load {j['load_seconds']:7.2f} s, render {j['seconds']:7.2f} s, "
      f"{j['samples_per_second'] / 1e6:.4f} Msamples/s, peak RSS {hwm / 1024:8.0f} MiB, peak RssAnon {anon / 1024:6.0f} MiB, "
      f"cache {j['brick_cache']}")
PY
}
run "default-128" "$root/scenes/explosion.json" --cache off
run "$res-$storage-build" "$scene" --cache on --cache-dir "$out/cache-$res-$storage"
run "$res-$storage-cached" "$scene" --cache on --cache-dir "$out/cache-$res-$storage"
ls -la "$out/cache-$res-$storage"
