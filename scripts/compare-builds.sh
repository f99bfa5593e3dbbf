#!/bin/bash
# Interleaved timing of two ember builds on the same scenes (medians of
# REPEATS runs; these VMs vary up to 2x between single runs).
# Usage: [COMPARE_CASES="ARGS;ARGS"] scripts/compare-builds.sh OLD_EMBER NEW_EMBER [REPEATS]
# An old build: git worktree add /tmp/old COMMIT && cmake -S /tmp/old -B /tmp/old/build -G Ninja
#   -DCMAKE_BUILD_TYPE=Release && cmake --build /tmp/old/build --target ember
set -euo pipefail
old=$1 new=$2 repeats=${3:-3}
cd "$(dirname "$0")/.."
out=$(mktemp -d)
cases=("scenes/explosion.json --exact off --estimator combined --width 256 --height 256 --spp 16"
       "scenes/explosion-scatter-thin.json --width 256 --height 256 --spp 8")
# COMPARE_CASES="case 1;case 2" replaces them (render arguments after `ember render`).
if [ -n "${COMPARE_CASES:-}" ]; then IFS=';' read -r -a cases <<< "$COMPARE_CASES"; fi
for rep in $(seq "$repeats"); do
  for c in "${!cases[@]}"; do
    for which in old new; do
      bin=$old; [ $which = new ] && bin=$new
      # shellcheck disable=SC2086
      "$bin" render ${cases[$c]} -o "$out/img.exr" --quiet --no-preview --stats-json "$out/$c-$which-$rep.json" >/dev/null
    done
  done
done
for c in "${!cases[@]}"; do
  echo "${cases[$c]}"
  for which in old new; do
    python3 - "$out" "$c" "$which" "$repeats" <<'PY'
import json, statistics, sys
out, c, which, n = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4])
runs = [json.load(open(f"{out}/{c}-{which}-{r}.json")) for r in range(1, n + 1)]
secs = [r["seconds"] for r in runs]
print(f"  {which}: median {statistics.median(secs):.2f} s (min {min(secs):.2f}, max {max(secs):.2f}), "
      f"steps/sample {runs[0]['steps_per_sample']:.1f}")
PY
  done
done
rm -rf "$out"
