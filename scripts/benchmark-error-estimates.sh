#!/usr/bin/env bash
# Benchmark (not a test): is the render's own error estimate honest (issue 30,
# analysis/replicate_error.h)? For each case one reference at REF_SPP (seed
# 999; its own estimated error is removed from every true error in
# quadrature), then for each seed a render at SPP and a render with
# --target-error TARGET. Prints per case the median, least and largest of
# estimated / true error over the seeds, at SPP and at the stop, with the
# stop's spp and how many samples it took against the ideal uniform render's
# (the least spp whose true error meets the target: the stop's spp x (true
# error at the stop / target)^(1/a), with a the rate the true error fell at
# between SPP and the stop, e ~ spp^-a, at least 0.5; and at least 16 spp, the
# least any stop takes); and for seed 1 the ideal count found directly (QMC's
# error is not a power law between nets).
# Needs Debian's python3-openimageio (ERROR_PYTHON names another Python with it).
# Usage: [SEEDS="1 2 ..."] [ERROR_CASES="name|scene|target|args;..."] \
#        scripts/benchmark-error-estimates.sh [SIZE] [SPP] [REF_SPP]
set -euo pipefail
cd "$(dirname "$0")/.."
size=${1:-64}; spp=${2:-16}; ref_spp=${3:-4096}
seeds=${SEEDS:-1 2 3 4 5 6 7 8 9 10}
ember=${EMBER:-build/ember}
out=${ERROR_OUT:-out/bench-error-estimates}; mkdir -p "$out"
bash scripts/make-scenes.sh >/dev/null
. scripts/error-cases.sh
error_cases "${ERROR_CASES:-}"
printf '| case | size | spp | estimated / true at %s spp: median (least..largest) | at the stop: median (least..largest) | stop spp median (range) | stop spp / ideal: median (largest) | seed 1: stop / ideal found by bisection |\n|---|---|---|---|---|---|---|---|\n' "$spp"
for c in "${cases[@]}"; do
  IFS='|' read -r name scene target args <<< "$c"
  ref=$out/$name-$size-ref.exr
  reference "$ref" "$scene" "$args" "$size" "$ref_spp"
  eref=$(attr "$ref" ember:estimated_error)
  rows=""
  for s in $seeds; do
    a=$out/$name-$size-s$s.exr; b=$out/$name-$size-s$s-stop.exr
    # shellcheck disable=SC2086
    "$ember" render "$scene" $args --width "$size" --height "$size" --spp "$spp" --seed "$s" --quiet --no-preview -o "$a" >/dev/null 2>&1
    # shellcheck disable=SC2086
    "$ember" render "$scene" $args --width "$size" --height "$size" --target-error "$target" --seed "$s" --quiet --no-preview \
      -o "$b" --stats-json "$b.json" >/dev/null 2>&1
    rows+="$(attr "$a" ember:estimated_error) $(relerr "$a" "$ref") $(python3 -c "import json,sys; j=json.load(open(sys.argv[1])); print(j['estimated_error'], j['spp'])" "$b.json") $(relerr "$b" "$ref")"$'\n'
  done
  # Seed 1's ideal count found directly: the least count of the sample grid (m 2^k, m 8..15) from 16 to its
  # stop whose true error meets the target, by bisection (the error taken as falling with spp).
  s1=$out/$name-$size-s1-stop.exr.json
  hi=$("$py" -c "import json,sys; print(json.load(open(sys.argv[1]))['spp'])" "$s1")
  grid=$("$py" -c "
import sys
lo, hi = 16, int(sys.argv[1]); g = []
for n in range(lo, hi + 1):
    k = max(0, n.bit_length() - 4)
    if n % (1 << k) == 0: g.append(n)
print(' '.join(map(str, g)))" "$hi")
  read -r -a g <<< "$grid"
  a=0; b=$((${#g[@]} - 1))
  while [ $a -lt $b ]; do
    m=$(((a + b) / 2)); img=$out/$name-$size-s1-at${g[$m]}.exr
    # shellcheck disable=SC2086
    "$ember" render "$scene" $args --width "$size" --height "$size" --spp "${g[$m]}" --seed 1 --quiet --no-preview -o "$img" >/dev/null 2>&1
    ok=$("$py" -c "import math,sys; e,r,t=map(float,sys.argv[1:]); print(int(math.sqrt(max(e*e-r*r,0)) <= t))" "$(relerr "$img" "$ref")" "$eref" "$target")
    if [ "$ok" = 1 ]; then b=$m; else a=$((m + 1)); fi
  done
  ideal1=${g[$a]}
  python3 - "$name" "$size" "$spp" "$target" "$eref" "$ideal1" <<PY
import statistics as st, sys, math
name, size, spp, target, eref, ideal1 = sys.argv[1], sys.argv[2], sys.argv[3], float(sys.argv[4]), float(sys.argv[5]), int(sys.argv[6])
rows = [list(map(float, l.split())) for l in """$rows""".strip().splitlines()]
def true(e): return math.sqrt(max(e * e - eref * eref, 1e-300))
r16 = [r[0] / true(r[1]) for r in rows]
rstop = [r[2] / true(r[4]) for r in rows]
spps = [r[3] for r in rows]
def rate(r):
    a = math.log(true(r[1]) / true(r[4])) / math.log(r[3] / float(spp)) if r[3] > float(spp) and true(r[1]) > true(r[4]) else 0.5
    return max(a, 0.5)
tt = [r[3] / max(16.0, r[3] * (true(r[4]) / target) ** (1.0 / rate(r))) for r in rows]  # at least the 16 spp every stop needs
f = lambda v: f"{st.median(v):.2f} ({min(v):.2f}..{max(v):.2f})"
print(f"| {name} | {size}^2 | {spp} | {f(r16)} | {f(rstop)} | {st.median(spps):.0f} ({min(spps):.0f}..{max(spps):.0f}) | {st.median(tt):.2f} ({max(tt):.2f}) | {rows[0][3] / ideal1:.2f} ({rows[0][3]:.0f} / {ideal1}) |")
PY
done
