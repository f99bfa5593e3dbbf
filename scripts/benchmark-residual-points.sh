#!/usr/bin/env bash
# Benchmark (not a test): error, time and efficiency of integrator.residual_points
# (docs/design.md "Residual integrals from point pairs"): for each case one
# reference at REF_SPP (seed 999, mode never), then for each seed the modes
# side by side (interleaved, so the machine's drift hits all alike), and
# optionally another build's default (OLD_EMBER, listed as "old"). Prints the
# median relMSE over the seeds (the reference's own share removed), the median
# render seconds, steps per sample, and each ratio to the first mode listed.
# Usage: [OLD_EMBER=path] [SEEDS="1 2 3"] [MODES="never after_scattering everywhere"]
#        [RESIDUAL_CASES="name|scene|args;..."] scripts/benchmark-residual-points.sh [SIZE] [SPP] [REF_SPP]
set -euo pipefail
cd "$(dirname "$0")/.."
size=${1:-64}; spp=${2:-64}; ref_spp=${3:-2048}
seeds=${SEEDS:-1 2 3}
ember=${EMBER:-build/ember}
old=${OLD_EMBER:-}
read -r -a modes <<< "${MODES:-never after_scattering everywhere}"
[ -n "$old" ] && modes=(old "${modes[@]}")
out=${RESIDUAL_OUT:-out/bench-residual-points}; mkdir -p "$out"
bash scripts/make-scenes.sh >/dev/null
cases=("smoke-fnee|scenes/explosion-blender-smoke.json|--technique fnee"
       "smoke-pt|scenes/explosion-blender-smoke.json|--technique pt"
       "thin-nee|scenes/explosion-scatter-thin.json|--technique nee"
       "sky-fnee|scenes/explosion-sky.json|--technique fnee"
       "no-scattering|scenes/explosion.json|--exact off")
if [ -n "${RESIDUAL_CASES:-}" ]; then IFS=';' read -r -a cases <<< "$RESIDUAL_CASES"; fi
for c in "${cases[@]}"; do
  IFS='|' read -r name scene args <<< "$c"
  ref=$out/$name-$size-ref.exr
  # shellcheck disable=SC2086
  [ -f "$ref" ] || "$ember" render "$scene" $args --residual-points never --width "$size" --height "$size" \
    --spp "$ref_spp" --seed 999 -o "$ref" --quiet --no-preview >/dev/null 2>&1
  log=$out/$name-$size.log; : > "$log"
  for seed in $seeds; do
    for m in "${modes[@]}"; do
      bin=$ember; extra="--residual-points $m"
      [ "$m" = old ] && { bin=$old; extra=""; }
      img=$out/$name-$size-$m-$seed.exr
      # shellcheck disable=SC2086
      "$bin" render "$scene" $args $extra --width "$size" --height "$size" --spp "$spp" --seed "$seed" \
        -o "$img" --quiet --no-preview --stats-json "$img.json" >/dev/null 2>&1
      err=$("$ember" compare "$img" "$ref" | awk '/^relMSE/{print $2}')
      echo "$m $err $(python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print(d['seconds'], d['steps_per_sample'])" "$img.json")" >> "$log"
    done
  done
  python3 - "$name" "$log" "$spp" "$ref_spp" "${modes[@]}" <<'PY'
import statistics, sys
name, log, k = sys.argv[1], sys.argv[2], float(sys.argv[3]) / float(sys.argv[4])
modes = sys.argv[5:]
rows = {m: [] for m in modes}
for line in open(log):
    m, e, t, s = line.split()
    rows[m].append((float(e) / (1 + k), float(t), float(s)))
first = None
print(f"{name}")
for m in modes:
    e = statistics.median(r[0] for r in rows[m]); t = statistics.median(r[1] for r in rows[m]); s = rows[m][0][2]
    first = first or (e, t)
    print(f"  {m:<17} relMSE {e:10.4g} ({e / first[0]:.3f})  time {t:6.2f} s ({t / first[1]:.3f})  "
          f"steps/sample {s:6.1f}  efficiency {first[0] * first[1] / (e * t):.3f}")
PY
done
