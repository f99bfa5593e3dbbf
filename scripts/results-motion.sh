#!/usr/bin/env bash
# docs/results.md, experiment 5: the seed's Fig. 2 (FNEE against NEE at equal
# samples, static and moving) on scenes/explosion-motion-scatter.json (albedo
# 0.2, transform blur over a half-frame shutter) or SCENE (e.g.
# scenes/explosion-velocity-scatter.json: velocity blur). Static: the same scene with
# the shutter closed. Prints each render's time (median of REPEATS) and FNEE's
# time overhead over NEE, static and moving; images in out/results/<scene>/.
# Usage: scripts/results-motion.sh [SIZE] [SPP] [REPEATS] [SCENE]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
size=${1:-128}; spp=${2:-64}; repeats=${3:-3}
moving=${4:-scenes/explosion-motion-scatter.json}
out=out/results/$(basename "$moving" .json)
[ "$moving" = scenes/explosion-motion-scatter.json ] && out=out/results/motion
mkdir -p "$out"
static="$out/explosion-static-scatter.json"
sed -e 's|"shutter": \[-0.25, 0.25\]|"shutter": [0, 0]|' -e "s|\"explosion.vdb\"|\"$root/scenes/explosion.vdb\"|" "$moving" >"$static"
for rep in $(seq "$repeats"); do
  for scene in static moving; do
    s=$moving; [ $scene = static ] && s=$static
    for t in nee fnee; do
      build/ember render "$s" --technique "$t" --spp "$spp" --width "$size" --height "$size" --quiet \
        -o "$out/$scene-$t.exr" --stats-json "$out/$scene-$t-$rep.json" >/dev/null
    done
  done
done
python3 - "$out" "$repeats" <<'PY'
import json, statistics, sys
out, n = sys.argv[1], int(sys.argv[2])
t = {}
for scene in ("static", "moving"):
    for tech in ("nee", "fnee"):
        runs = [json.load(open(f"{out}/{scene}-{tech}-{r}.json")) for r in range(1, n + 1)]
        t[scene, tech] = statistics.median(r["seconds"] for r in runs)
        print(f"{scene:>6} {tech:>4}: {t[scene, tech]:.2f} s (median of {n}), {runs[0]['steps_per_sample']:.0f} steps/sample")
for scene in ("static", "moving"):
    print(f"{scene}: fnee takes {100 * (t[scene, 'fnee'] / t[scene, 'nee'] - 1):+.0f}% over nee")
print(f"moving over static: nee {t['moving', 'nee'] / t['static', 'nee']:.2f}x, fnee {t['moving', 'fnee'] / t['static', 'fnee']:.2f}x")
PY
