#!/usr/bin/env bash
# Benchmark (not a test): does `--adaptive` pay (issue 30)? For each case and
# seed, interleaved: a uniform `--target-error` render, then an adaptive one
# per tile size, each timed and compared with a reference of seed 999 at
# REF_SPP (its own estimated error removed in quadrature; the references of
# scripts/benchmark-error-estimates.sh are reused when they exist). Prints per
# case and mode the medians of seconds, spp and true error, and the median
# over seeds of adaptive / uniform seconds, as run and at equal true error
# (seconds x (true error / the uniform render's)^2: time goes as the error's
# inverse square).
# Needs Debian's python3-openimageio (ERROR_PYTHON names another Python with it).
# Usage: [SEEDS="1 2 3"] [TILES="4 8 16"] [ADAPTIVE_CASES="name|scene|target|args;..."] \
#        scripts/benchmark-adaptive.sh [SIZE] [REF_SPP]
set -euo pipefail
cd "$(dirname "$0")/.."
size=${1:-64}; ref_spp=${2:-4096}
seeds=${SEEDS:-1 2 3}
tiles=${TILES:-8}
ember=${EMBER:-build/ember}
out=${ADAPTIVE_OUT:-out/bench-adaptive}; mkdir -p "$out"
refs=${ERROR_OUT:-out/bench-error-estimates}; mkdir -p "$refs"
bash scripts/make-scenes.sh >/dev/null
. scripts/error-cases.sh
error_cases "${ADAPTIVE_CASES:-}"
rows=$out/rows-$size.txt; : > "$rows"
for c in "${cases[@]}"; do
  IFS='|' read -r name scene target args <<< "$c"
  ref=$refs/$name-$size-ref.exr
  reference "$ref" "$scene" "$args" "$size" "$ref_spp"
  eref=$(attr "$ref" ember:estimated_error)
  for s in $seeds; do
    for mode in uniform $tiles; do
      extra=(); [ "$mode" = uniform ] || extra=(--adaptive --adaptive-tile "$mode")
      b=$out/$name-$size-s$s-$mode.exr
      # shellcheck disable=SC2086
      "$ember" render "$scene" $args --width "$size" --height "$size" --target-error "$target" --seed "$s" --quiet --no-preview \
        -o "$b" --stats-json "$b.json" "${extra[@]}" >/dev/null 2>&1
      echo "$name $s $mode $(relerr "$b" "$ref") $eref $("$py" -c "
import json, sys; j = json.load(open(sys.argv[1])); a = j.get('adaptive') or {}
print(j['seconds'], j['spp'], j['estimated_error'], int(a.get('uniform', False)), a.get('refinements', 0), a.get('pilot_seconds', 0))" "$b.json")" >> "$rows"
    done
  done
done
"$py" - "$rows" "$size" <<'PY'
import math, statistics as st, sys
rows = [l.split() for l in open(sys.argv[1]) if l.strip()]
size = sys.argv[2]
def true_error(e, eref): return math.sqrt(max(float(e) ** 2 - float(eref) ** 2, 0.0))
by = {}
for name, seed, mode, e, eref, sec, spp, est, uni, stages, pilot in rows:
    by.setdefault(name, {}).setdefault(mode, {})[seed] = (true_error(e, eref), float(sec), float(spp), float(est), int(uni), int(stages), float(pilot))
print(f"| case | size | mode | seconds (median) | spp (median) | true error (median) | adaptive / uniform seconds: as run, median (range) | at equal true error, median (range) | rendered uniformly | stages (median) |")
print("|---|---|---|---:|---:|---:|---|---|---:|---:|")
for name, modes in by.items():
    u = modes.get("uniform", {})
    for mode, runs in modes.items():
        sec = st.median(r[1] for r in runs.values()); spp = st.median(r[2] for r in runs.values()); err = st.median(r[0] for r in runs.values())
        if mode == "uniform":
            print(f"| {name} | {size} | uniform | {sec:.2f} | {spp:.0f} | {err:.4f} | | | | |"); continue
        ratio = [runs[s][1] / u[s][1] for s in runs if s in u]
        equal = [runs[s][1] / u[s][1] * (runs[s][0] / u[s][0]) ** 2 for s in runs if s in u and u[s][0] > 0]
        f = lambda v: f"{st.median(v):.2f} ({min(v):.2f}..{max(v):.2f})" if v else "-"
        print(f"| {name} | {size} | adaptive, tiles of {mode} | {sec:.2f} | {spp:.0f} | {err:.4f} | {f(ratio)} | {f(equal)} | "
              f"{sum(r[4] for r in runs.values())} of {len(runs)} | {st.median(r[5] + 1 for r in runs.values()):.0f} |")
PY
