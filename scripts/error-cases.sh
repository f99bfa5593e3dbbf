# Sourced (not run) by the accuracy benchmarks, benchmark-error-estimates.sh and
# benchmark-adaptive.sh: their default cases, the Python with OpenImageIO, and
# the helpers they share. Expects $ember (the binary) to be set.
# Cases are "name|scene|target|args"; a non-empty $1 (';'-separated) replaces them.
error_cases() {
  cases=("exact|scenes/explosion.json|0.002|"
         "combined|scenes/explosion.json|0.01|--exact off"
         "thin-nee|scenes/explosion-scatter-thin.json|0.05|--technique nee"
         "thin-fnee|scenes/explosion-scatter-thin.json|0.05|--technique fnee"
         "sky-nee|scenes/explosion-sky.json|0.05|--technique nee")
  if [ -n "${1:-}" ]; then IFS=';' read -r -a cases <<< "$1"; fi
}
py=${ERROR_PYTHON:-/usr/bin/python3}  # with OpenImageIO's module (Debian python3-openimageio)
attr() { "$py" -c "import OpenImageIO as o,sys; print(o.ImageInput.open(sys.argv[1]).spec().getattribute(sys.argv[2]))" "$1" "$2"; }
relerr() { "$ember" compare "$1" "$2" | awk '/^relative error/ {print $3}'; }
# reference FILE SCENE "ARGS" SIZE SPP: seed 999's render at SPP, made once (kept for later runs).
reference() {
  # shellcheck disable=SC2086
  [ -f "$1" ] || "$ember" render "$2" $3 --width "$4" --height "$4" --spp "$5" --seed 999 --quiet --no-preview -o "$1" >/dev/null 2>&1
}
