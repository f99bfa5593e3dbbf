#!/usr/bin/env bash
# docs/results.md, experiment 6: what an accuracy costs. Renders the default
# scenes with `render --target-error` (uniform sampling) for each technique and
# prints spp, seconds and the estimated error at the stop; a target a run does
# not reach within --time is extrapolated from where it stopped
# (seconds * (estimated / target)^2: error falls as 1/sqrt(spp)).
# Usage: scripts/results-target-error.sh [SIZE] [TIME_CAP]   (TABULATE_ONLY=1: print the table of the last run)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
size=${1:-64}; cap=${2:-240}
out=out/results/target-error
mkdir -p "$out"
run() {  # name scene target args...
  local name=$1 scene=$2 target=$3; shift 3
  build/ember render "$scene" --target-error "$target" --time "$cap" --width "$size" --height "$size" --quiet \
    --no-preview -o "$out/$name.exr" --stats-json "$out/$name.json" "$@" >/dev/null 2>&1 || true
}
if [ "${TABULATE_ONLY:-0}" != 1 ]; then
run exact-1 scenes/explosion.json 0.01
run exact-0.1 scenes/explosion.json 0.001
run combined-1 scenes/explosion.json 0.01 --exact off
run combined-0.1 scenes/explosion.json 0.001 --exact off
for t in pt nee fnee fnee-connected; do run "scatter-$t-1" scenes/explosion-scatter-thin.json 0.01 --technique "$t"; done
fi
python3 - "$out" <<'PY'
import json, os, sys
out = sys.argv[1]
rows = [("explosion.json", "exact", "exact"), ("explosion.json", "combined (stochastic)", "combined"),
        ("explosion-scatter-thin.json", "pt", "scatter-pt"), ("explosion-scatter-thin.json", "nee", "scatter-nee"),
        ("explosion-scatter-thin.json", "fnee", "scatter-fnee"), ("explosion-scatter-thin.json", "fnee-connected", "scatter-fnee-connected")]
def at(j):  # seconds when the last estimate was made (the render went on to its cap)
    return j["seconds"] * j["estimated_error_spp"] / max(j["spp"], 1)
def cell(name, target):
    p = f"{out}/{name}.json"
    if not os.path.exists(p): return "-"
    j = json.load(open(p))
    e = j.get("estimated_error")
    if j.get("target_met"): return f"{j['seconds']:.1f} s, {j['spp']} spp (est. {e:.2g})"
    if e is None: return f"not reached in {j['seconds']:.0f} s"
    return f"~{at(j) * (e / target) ** 2:.0f} s extrapolated (est. {e:.2g} at {j['estimated_error_spp']} spp)"
print("| scene | technique | to 1% | to 0.1% |")
print("|---|---|---|---|")
for scene, label, base in rows:
    one = cell(f"{base}-1", 0.01)
    tenth = cell(f"{base}-0.1", 0.001) if os.path.exists(f"{out}/{base}-0.1.json") else None
    if tenth is None:
        j = json.load(open(f"{out}/{base}-1.json")) if os.path.exists(f"{out}/{base}-1.json") else None
        tenth = f"~{at(j) * (j['estimated_error'] / 0.001) ** 2:.0f} s extrapolated" if j and j.get("estimated_error") else "-"
    print(f"| {scene} | {label} | {one} | {tenth} |")
PY
