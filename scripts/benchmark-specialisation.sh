#!/usr/bin/env bash
# Benchmark (not a test): time per sample of the pipelines specialised to the
# scene's effects against the general kernel (every effect compiled in),
# interleaved REPS times; and the pipeline creation time of each. Scenes:
# emission-absorption only (the default explosion, stochastic and exact),
# scattering without environment (explosion-scatter-thin), full (explosion-sky).
# Usage: scripts/benchmark-specialisation.sh [SPP] [REPS] [SIZE]
set -euo pipefail
cd "$(dirname "$0")/.."
spp=${1:-8}; reps=${2:-3}; size=${3:-128}
out=out/bench-specialisation; mkdir -p "$out"
bash scripts/make-scenes.sh
: > "$out/runs.txt"
for rep in $(seq "$reps"); do
  for cfg in "explosion --exact off" "explosion" "explosion-scatter-thin" "explosion-sky"; do
    set -- $cfg
    scene=$1; shift
    for variant in specialised general; do
      flag=""; [ "$variant" = general ] && flag="--general-kernel"
      build/ember render scenes/$scene.json "$@" $flag -o "$out/img.exr" --spp "$spp" --width "$size" --height "$size" \
        --quiet --no-preview --stats-json "$out/s.json" 2>/dev/null
      python3 -c "import json,sys;d=json.load(open('$out/s.json'));print('$scene${*:+ $*}'.replace(' ','_'), '$variant', (d['seconds']-d['pipeline_seconds'])/d['spp'], d['pipeline_seconds'])" >> "$out/runs.txt"
    done
  done
done
python3 - "$out/runs.txt" <<'PY'
import sys, statistics, collections
rows = [l.split() for l in open(sys.argv[1])]
per = collections.defaultdict(list); pipe = collections.defaultdict(list)
for scene, variant, t, p in rows:
    per[(scene, variant)].append(float(t)); pipe[(scene, variant)].append(float(p))
print(f"{'scene':<28} {'s/spp special':>14} {'s/spp general':>14} {'speed-up':>9} {'pipelines special':>18} {'general':>8}")
for scene in dict.fromkeys(r[0] for r in rows):
    s = statistics.median(per[(scene, 'specialised')]); g = statistics.median(per[(scene, 'general')])
    ps = statistics.median(pipe[(scene, 'specialised')]); pg = statistics.median(pipe[(scene, 'general')])
    print(f"{scene:<28} {s:14.4f} {g:14.4f} {g / s:9.3f} {ps:17.2f}s {pg:7.2f}s")
PY
