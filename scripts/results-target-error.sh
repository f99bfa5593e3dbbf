#!/usr/bin/env bash
# docs/results.md, experiment 6: what an accuracy costs, uniform against
# adaptive sampling. Renders the default scenes with `render --target-error`
# (uniform: stops where the bound of its estimate meets it)
# and with `--adaptive` (render/adaptive_sampling.h), one after the other for
# each case, and prints seconds, spp and the estimated error at the stop.
# A uniform render may overshoot its target (the stop lands on the sample
# grid, or a power of two where QMC gains), so it is also given at the exact spp it needed: seconds * (estimate /
# target)^2 (error falls as 1/sqrt(spp)); the ratio is against that. Targets
# out of reach here (1% and 0.1% with scattering) are extrapolated the same way
# from the target measured (5%).
# Usage: scripts/results-target-error.sh [SIZE] [TIME_CAP]   (TABULATE_ONLY=1: print the table of the last run)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
size=${1:-64}; cap=${2:-400}
out=out/results/target-error
mkdir -p "$out"
run() {  # name scene target args...
  local name=$1 scene=$2 target=$3; shift 3
  for mode in uniform adaptive; do
    local extra=()
    [ "$mode" = adaptive ] && extra=(--adaptive)
    build/ember render "$scene" --target-error "$target" --time "$cap" --width "$size" --height "$size" --quiet \
      --no-preview -o "$out/$name-$mode.exr" --stats-json "$out/$name-$mode.json" "${extra[@]}" "$@" >/dev/null 2>&1 || true
  done
}
if [ "${TABULATE_ONLY:-0}" != 1 ]; then
run exact-1 scenes/explosion.json 0.01
run exact-0.1 scenes/explosion.json 0.001
run combined-1 scenes/explosion.json 0.01 --exact off
run combined-0.1 scenes/explosion.json 0.001 --exact off
for t in ${TECHNIQUES:-pt nee fnee fnee-connected}; do run "scatter-$t-5" scenes/explosion-scatter-thin.json 0.05 --technique "$t"; done
fi
python3 - "$out" <<'PY'
import json, os, sys
out = sys.argv[1]
rows = [("explosion.json", "exact", "exact-1", 0.01), ("explosion.json", "exact", "exact-0.1", 0.001),
        ("explosion.json", "combined (stochastic)", "combined-1", 0.01),
        ("explosion.json", "combined (stochastic)", "combined-0.1", 0.001)]
rows += [("explosion-scatter-thin.json", t, f"scatter-{t}-5", 0.05) for t in ("pt", "nee", "fnee", "fnee-connected")]
def load(name):
    p = f"{out}/{name}.json"
    return json.load(open(p)) if os.path.exists(p) else None
def needed(j, target):  # seconds at the exact samples the target needs, at least 16 spp (pilot included for adaptive)
    e = j.get("estimated_error")
    if e is None: return None
    pilot = j.get("adaptive", {}).get("pilot_seconds", 0.0) if j.get("adaptive") else 0.0
    return pilot + (j["seconds"] - pilot) * max((e / target) ** 2, 16.0 / j["spp"])
print("| scene | technique | target | uniform (as run) | uniform at the spp needed | adaptive | uniform / adaptive | to 1% (uniform / adaptive) | to 0.1% |")
print("|---|---|---|---|---|---|---|---|---|")
for scene, label, base, target in rows:
    u, a = load(f"{base}-uniform"), load(f"{base}-adaptive")
    if not u or not a: continue
    eu, ea = u.get("estimated_error"), a.get("estimated_error")
    cu = f"{u['seconds']:.1f} s, {u['spp']} spp (est. {eu:.2g}){'' if u['target_met'] else ', not met'}"
    nu = needed(u, target)
    ad = a["adaptive"]
    ca = (f"{a['seconds']:.1f} s, {ad['mean_spp']:.0f} spp mean ({ad['min_spp']}..{ad['max_spp']}), est. {ea:.2g}"
          f"{', %d stages' % (ad['refinements'] + 1) if ad['refinements'] else ''}{', uniform' if ad.get('uniform') else ''}"
          f"{'' if a['target_met'] else ', not met'}")
    ratio = f"{u['seconds'] / a['seconds']:.2f}x as run, {nu / a['seconds']:.2f}x at the spp needed" if nu else "-"
    far = ""
    if target > 0.01:  # extrapolated: time scales as (target / new target)^2
        na = needed(a, target)
        far = " | ".join(f"~{nu * (target / t) ** 2:.0f} s / ~{na * (target / t) ** 2:.0f} s" for t in (0.01, 0.001))
    else:
        far = "- | -"
    print(f"| {scene} | {label} | {target:g} | {cu} | {nu:.1f} s | {ca} | {ratio} | {far} |")
PY
