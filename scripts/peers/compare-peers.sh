#!/usr/bin/env bash
# Peers side by side (issues 14 and 28): ember against pbrt-v4 (CPU), Mitsuba 3 (llvm_ad_rgb) and Blender's
# Cycles (CPU, Debian's blender) on four scenes.
# A benchmark, not a test: CI does not run it. Always exits 0 when a peer or a Python module is missing
# (it says what is missing: scripts/peers/README.md, "Where the peers come from").
#
#   "grid"  ("pbrt grid"): ember's `mkvol explosion --res 64` density plus a grey per-voxel Le grid
#           (temperature / 3000), sigma_t = 3 * density, albedo 0.5, isotropic, emission k_e = sigma_a Le
#           (ember weighting "absorption" = pbrt-v4's media), no other light, max depth 16.
#           ember pt and fnee (default combined/residual estimator) vs pbrt-v4 volpath on a uniformgrid medium.
#   "cloud" : a procedural 64^3 cloud (numpy; ember's mkvol has no cloud), sigma_t = 6 * density, albedo 0.8,
#           constant environment radiance 1, no emission, max depth 16.
#           ember pt and nee vs Mitsuba 3 volpath on a heterogeneous medium (Mitsuba has no emissive media).
#   "fire"  : `mkvol explosion --res PEERS_BLENDER_RES` as Blender's fluid cache writes it (temperature / 1000),
#           volume.convention "blender", a Principled Volume with Color black (no scattering), Density 1.5,
#           Blackbody Intensity 1: ember (exact integration) vs Cycles, the scene translated from ember's JSON by
#           scripts/peers/cycles_render.py under `blender -b`.
#   "smoke" : the same fire scattering (Color 0.8): ember pt and fnee vs Cycles.
#   "tgrid" : (not in the default set) pbrt's temperature convention: the 64^3 explosion's temperature grid as
#           pbrt-v4's uniformgrid `temperature` (Lescale ones) against ember's volume.convention "pbrt"; its
#           agreement row is issue 28's pbrt target (channel means within 3%, block RMS within 3%).
#           For both, agreement.tsv holds the targets' measures (luminance and channel means, 16x16 block RMS).
#
# For each renderer/technique at equal spp: wall clock of the render command and the renderer's own render
# time, MSE against that renderer's own long reference (PEERS_REF_FACTOR x the spp, cached), efficiency
# 1 / (MSE * time), ember/peer ratios, and a check that ember's and the peer's references agree.
#
# Environment (defaults in brackets):
#   PEERS_OUT [out/peers]   cache and output folder (scenes, references, renders, table.md)
#   PEERS_RES [256]         film width = height      PEERS_SPP [64]       spp of the timed renders
#   PEERS_REF_FACTOR [16]   reference spp = this x PEERS_SPP             PEERS_GRID_RES [64]  voxels across
#   PEERS_THREADS [2]       threads for every renderer (pbrt --nthreads, dr.set_thread_count, LP_NUM_THREADS)
#   PEERS_NICE [10]         nice level of every render   PEERS_SCENES ["grid cloud fire smoke"]
#   EMBER [build/ember]  PBRT [$PEERS_HOME/pbrt-v4/build/pbrt]  MITSUBA_PYTHON [$PEERS_HOME/mitsuba-python]
#   BLENDER [blender]       Blender (Debian 12: apt-get install blender, 3.4.1)
#   PEERS_HOME [${XDG_CACHE_HOME:-~/.cache}/ember/peers]   where the peers built outside the repository live
#   PEERS_BLENDER_RES [128] voxels across the fire / smoke explosion
#   PEERS_PYTHON            a Python 3 with numpy and pyopenvdb (default: the first of python3, /usr/bin/python3
#                           that has both)
# Quick try: PEERS_RES=64 PEERS_SPP=4 PEERS_REF_FACTOR=16 scripts/peers/compare-peers.sh
set -uo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
cd "$root"

OUT=${PEERS_OUT:-out/peers}
RES=${PEERS_RES:-256}
SPP=${PEERS_SPP:-64}
REF_FACTOR=${PEERS_REF_FACTOR:-16}
GRID_RES=${PEERS_GRID_RES:-64}
THREADS=${PEERS_THREADS:-2}
NICE=${PEERS_NICE:-10}
SCENES=${PEERS_SCENES:-grid cloud fire smoke}
EMBER=${EMBER:-build/ember}
PEERS_HOME=${PEERS_HOME:-${XDG_CACHE_HOME:-$HOME/.cache}/ember/peers}
PBRT=${PBRT:-$PEERS_HOME/pbrt-v4/build/pbrt}
MITSUBA_PYTHON=${MITSUBA_PYTHON:-$PEERS_HOME/mitsuba-python}
BLENDER=${BLENDER:-blender}
BLENDER_RES=${PEERS_BLENDER_RES:-128}
REF_SPP=$((SPP * REF_FACTOR))
README_PEERS=scripts/peers/README.md
export LP_NUM_THREADS=$THREADS   # lavapipe's thread count (ember's default device on these machines)

say() { printf '%s\n' "$*" >&2; }

if [ ! -x "$EMBER" ]; then
  say "compare-peers: no ember binary at $EMBER (build it: cmake --build build), nothing to compare"
  exit 0
fi
EMBER=$(cd "$(dirname "$EMBER")" && pwd)/$(basename "$EMBER")

# A Python with numpy + pyopenvdb builds the scenes (ember's own VDB is read back for the peers' grids).
PY=""
for cand in ${PEERS_PYTHON:-python3 /usr/bin/python3}; do
  if command -v "$cand" >/dev/null 2>&1 && "$cand" -c "import numpy, pyopenvdb, OpenImageIO" >/dev/null 2>&1; then PY=$cand; break; fi
done
if [ -z "$PY" ]; then
  say "compare-peers: needs a Python 3 with numpy, OpenVDB's module (pyopenvdb) and OpenImageIO's to build the scenes."
  say "  Debian: apt-get install python3-openvdb python3-numpy python3-openimageio   (then /usr/bin/python3 has them), or set PEERS_PYTHON"
  exit 0
fi

have_pbrt=0; have_mitsuba=0; have_cycles=0
if command -v "$BLENDER" >/dev/null 2>&1 && "$BLENDER" -b --factory-startup --python-expr "import bpy" >/dev/null 2>&1; then
  have_cycles=1
fi
[ -x "$PBRT" ] && have_pbrt=1
if [ -x "$MITSUBA_PYTHON" ] && "$MITSUBA_PYTHON" -c "import mitsuba as mi; mi.set_variant('llvm_ad_rgb')" >/dev/null 2>&1; then
  have_mitsuba=1
fi

mkdir -p "$OUT"
OUT=$(cd "$OUT" && pwd)
tag=${RES}x${RES}-g${GRID_RES}-b${BLENDER_RES}
SC=$OUT/scenes-$tag
REFS=$OUT/refs
RUNS=$OUT/runs-$tag-spp$SPP
mkdir -p "$REFS" "$RUNS"

# Scenes: rebuilt when missing or older than the generator or ember.
if [ ! -f "$SC/scenes.json" ] || [ "$here/peers_scenes.py" -nt "$SC/scenes.json" ] || [ "$EMBER" -nt "$SC/scenes.json" ]; then
  say "compare-peers: building scenes in $SC"
  rm -rf "$SC"
  if ! nice -n "$NICE" "$PY" "$here/peers_scenes.py" "$SC" --ember "$EMBER" --grid-res "$GRID_RES" \
      --blender-res "$BLENDER_RES" --width "$RES" --height "$RES" --spp "$SPP" >/dev/null; then
    say "compare-peers: scene generation failed"; exit 1
  fi
fi

RESULTS=$RUNS/results.tsv     # scene renderer technique spp wall_s own_s mse relmse mean ref
CROSS=$RUNS/cross.tsv         # scene peer ember_ref peer_ref mean_ember mean_peer rmse
: >"$RESULTS"; : >"$CROSS"
LECHECK=$RUNS/lecheck.tsv; : >"$LECHECK"
AGREE=$RUNS/agreement.tsv; : >"$AGREE"     # scene peer lum r g b block_rms block_rms_all used blocks

now() { date +%s.%N; }
elapsed() { awk -v a="$1" -v b="$2" 'BEGIN{printf "%.3f", b - a}'; }
cmp_field() { "$EMBER" compare "$1" "$2" | awk -v k="$3" '$0 ~ "^"k" " {print $NF}'; }

# render_ember SCENE.json TECHNIQUE SPP OUT.exr SEED -> prints "wall own"
render_ember() {
  local t0 t1
  t0=$(now)
  nice -n "$NICE" "$EMBER" render "$1" -o "$4" --technique "$2" --spp "$3" --seed "$5" --width "$RES" --height "$RES" \
    --quiet --no-preview --write-every 100000 --stats-json "$4.json" >"$4.log" 2>&1 || { say "ember failed: $(tail -3 "$4.log")"; return 1; }
  t1=$(now)
  rm -f "$4.film"   # the resume state (--resume); not needed here
  echo "$(elapsed "$t0" "$t1") $("$PY" -c "import json,sys; print(json.load(open(sys.argv[1]))['seconds'])" "$4.json")"
}

# render_pbrt SCENE.pbrt SPP OUT.exr SEED -> "wall own" (own: pbrt's progress-bar render time, 0.1 s resolution)
render_pbrt() {
  local t0 t1 own
  t0=$(now)
  nice -n "$NICE" "$PBRT" --nthreads "$THREADS" --spp "$2" --seed "$4" --outfile "$3" "$1" >"$3.log" 2>&1 \
    || { say "pbrt failed: $(tail -3 "$3.log")"; return 1; }
  t1=$(now)
  own=$(tr '\r' '\n' <"$3.log" | grep -o '([0-9.]*s)' | tail -1 | tr -d '()s')
  echo "$(elapsed "$t0" "$t1") ${own:-nan}"
}

# render_mitsuba CLOUD.npz SPP OUT.exr SEED -> "wall own" (own: mi.render + evaluation, in process)
render_mitsuba() {
  local t0 t1
  t0=$(now)
  nice -n "$NICE" "$MITSUBA_PYTHON" "$here/mitsuba_render.py" "$1" "$3" --spp "$2" --seed "$4" --threads "$THREADS" \
    >"$3.log" 2>&1 || { say "mitsuba failed: $(tail -3 "$3.log")"; return 1; }
  t1=$(now)
  echo "$(elapsed "$t0" "$t1") $("$PY" -c "import json,sys; print(json.loads(open(sys.argv[1]).read().strip().splitlines()[-1])['seconds'])" "$3.log")"
}

# render_cycles SCENE.json SPP OUT.exr SEED -> "wall own" (own: bpy.ops.render.render in process)
render_cycles() {
  local t0 t1
  t0=$(now)
  nice -n "$NICE" "$BLENDER" -b --factory-startup -t "$THREADS" -P "$here/cycles_render.py" -- "$1" "$3" --spp "$2" \
    --seed "$4" --width "$RES" --height "$RES" --threads "$THREADS" >"$3.log" 2>&1 \
    || { say "cycles failed: $(tail -3 "$3.log")"; return 1; }
  t1=$(now)
  # Blender prints more after the script's JSON line ("Blender quit"): take the last JSON line.
  echo "$(elapsed "$t0" "$t1") $("$PY" -c "import json,sys; print(json.loads([l for l in open(sys.argv[1]) if l.startswith('{')][-1])['seconds'])" "$3.log")"
}

# ensure_ref KIND ARGS... : the cached reference (seed 999, REF_SPP), rendered once.
ensure_ref() {
  local kind=$1 scene=$2 tech=$3 ref=$4 tmp
  if [ -f "$ref" ]; then return 0; fi
  say "compare-peers: reference $(basename "$ref") ($REF_SPP spp; cached in $REFS)"
  tmp=$REFS/partial-$(basename "$ref")
  case $kind in
    ember)   render_ember "$scene" "$tech" "$REF_SPP" "$tmp" 999 >"$ref.time" || return 1 ;;
    pbrt)    render_pbrt "$scene" "$REF_SPP" "$tmp" 999 >"$ref.time" || return 1 ;;
    mitsuba) render_mitsuba "$scene" "$REF_SPP" "$tmp" 999 >"$ref.time" || return 1 ;;
    cycles)  render_cycles "$scene" "$REF_SPP" "$tmp" 999 >"$ref.time" || return 1 ;;
  esac
  for x in log json; do [ -f "$tmp.$x" ] && mv "$tmp.$x" "$ref.$x"; done
  mv "$tmp" "$ref"
}

# measure SCENE RENDERER TECH IMG REF "wall own"
measure() {
  local c mse
  c=$("$EMBER" compare "$4" "$5")
  mse=$(awk '/^RMSE /{printf "%.6g", $2 * $2}' <<<"$c")
  printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$1" "$2" "$3" "$SPP" $6 "$mse" \
    "$(awk '/^relMSE /{print $2}' <<<"$c")" "$(awk '/^mean A /{print $3}' <<<"$c")" "$(basename "$5")" >>"$RESULTS"
}

cross() {  # SCENE PEER EMBER_REF PEER_REF
  local c
  c=$("$EMBER" compare "$3" "$4")
  printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$1" "$2" "$(basename "$3")" "$(basename "$4")" \
    "$(awk '/^mean A /{print $3}' <<<"$c")" "$(awk '/^mean B /{print $3}' <<<"$c")" "$(awk '/^RMSE /{print $2}' <<<"$c")" >>"$CROSS"
}

# pbrt's Le normalisation: homogeneous slab, sigma_a 1, thickness 1, rgb Le [1 1 1]; closed form 1 - e^-1.
if [ $have_pbrt = 1 ]; then
  if render_pbrt "$SC/lecheck/slab.pbrt" 1024 "$RUNS/slab-pbrt.exr" 0 >/dev/null; then
    "$PY" - "$EMBER" "$RUNS/slab-pbrt.exr" "$MITSUBA_PYTHON" "$have_mitsuba" >"$LECHECK" <<'EOF'
import math, subprocess, sys
ember, exr, mpy, have_mi = sys.argv[1:5]
closed = 1.0 - math.exp(-1.0)
out = subprocess.run([ember, "compare", exr, exr], capture_output=True, text=True).stdout
mean = float([l.split()[-1] for l in out.splitlines() if l.startswith("mean A")][0])
chan = ""
if have_mi == "1":  # per-channel means need an EXR reader: Mitsuba's Bitmap
    r = subprocess.run([mpy, "-c", "import sys, numpy as np, mitsuba as mi; mi.set_variant('scalar_rgb');"
                        "a = np.array(mi.Bitmap(sys.argv[1]))[..., :3]; print(*(a.mean((0, 1)) / %r))" % closed, exr],
                       capture_output=True, text=True)
    chan = r.stdout.strip()
print("%.5f\t%.5f\t%s" % (mean, mean / closed, chan))
EOF
  fi
fi

for scene in $SCENES; do
  case $scene in
    grid)  ejson=$SC/grid/grid.json;   techs="pt fnee"; reftech=fnee; peer=pbrt ;;
    cloud) ejson=$SC/cloud/cloud.json; techs="pt nee";  reftech=nee;  peer=mitsuba ;;
    tgrid) ejson=$SC/tgrid/tgrid.json; techs="pt fnee"; reftech=fnee; peer=pbrt ;;
    fire)  ejson=$SC/blender/fire.json; techs="pt";      reftech=pt;   peer=cycles ;;   # exact integration
    smoke) ejson=$SC/blender/smoke.json; techs="pt fnee"; reftech=fnee; peer=cycles ;;
    *) say "compare-peers: unknown scene $scene (grid, cloud, tgrid, fire, smoke)"; continue ;;
  esac
  hkey=$scene; case $scene in fire|smoke) hkey=blender ;; esac
  # References are cached by the scene's content hash (voxels, parameters, camera, film); delete
  # $PEERS_OUT/refs to re-render them after changing a renderer.
  h=$("$PY" -c "import json,sys; print(json.load(open(sys.argv[1]))[sys.argv[2]]['hash'])" "$SC/scenes.json" "$hkey")
  eref=$REFS/$scene-$tag-$h-ember-$reftech-spp$REF_SPP.exr
  if ensure_ref ember "$ejson" "$reftech" "$eref"; then
    for t in $techs; do
      img=$RUNS/$scene-ember-$t.exr
      if tm=$(render_ember "$ejson" "$t" "$SPP" "$img" 1); then measure "$scene" ember "$t" "$img" "$eref" "$tm"; fi
    done
  fi
  # The peer's input and renderer, then one path for both peers.
  input=""
  if [ $peer = pbrt ] && [ $have_pbrt = 1 ]; then input=$SC/$scene/$scene.pbrt; fi
  if [ $peer = mitsuba ] && [ $have_mitsuba = 1 ]; then input=$SC/cloud/cloud.npz; fi
  if [ $peer = cycles ] && [ $have_cycles = 1 ]; then input=$ejson; fi
  if [ -n "$input" ]; then
    pref=$REFS/$scene-$tag-$h-$peer-spp$REF_SPP.exr
    if ensure_ref $peer "$input" - "$pref"; then
      img=$RUNS/$scene-$peer.exr
      if tm=$(render_$peer "$input" "$SPP" "$img" 1); then measure "$scene" $peer volpath "$img" "$pref" "$tm"; fi
      [ -f "$eref" ] && cross "$scene" $peer "$eref" "$pref"
      if { [ $peer = cycles ] || [ $scene = tgrid ]; } && [ -f "$eref" ]; then
        printf '%s\t%s\t%s\n' "$scene" $peer "$("$PY" "$here/agreement.py" "$eref" "$pref")" >>"$AGREE"
      fi
    fi
  fi
done

"$PY" "$here/peers_table.py" --results "$RESULTS" --cross "$CROSS" --lecheck "$LECHECK" --agreement "$AGREE" \
  --res "$RES" --spp "$SPP" --ref-spp "$REF_SPP" --grid-res "$GRID_RES" --threads "$THREADS" \
  --pixels $((RES * RES)) --ref-factor "$REF_FACTOR" --have-pbrt "$have_pbrt" --have-mitsuba "$have_mitsuba" --have-cycles "$have_cycles" --blender "$BLENDER" --blender-res "$BLENDER_RES" --pbrt "$PBRT" --mitsuba-python "$MITSUBA_PYTHON" \
  --readme "$README_PEERS" --scenes "$SCENES" --out "$OUT/table.md"
exit 0
