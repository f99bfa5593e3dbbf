#!/usr/bin/env bash
# One command for a newcomer on Debian 12: installs the Debian packages
# (scripts/install-deps.sh), configures and builds ember into build/, writes the
# scenes' volumes and renders the default scene to out/explosion.exr (+ .png).
# Pass --no-render to stop after the build (CI does).
set -euo pipefail
cd "$(dirname "$0")/.."

render=1
for arg in "$@"; do
  case "$arg" in
    --no-render) render=0 ;;
    *) echo "setup.sh: unknown option $arg" >&2; exit 2 ;;
  esac
done

bash scripts/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build build -j "$(nproc)"
bash scripts/make-scenes.sh

if [ "$render" = 1 ]; then
  mkdir -p out
  build/ember render scenes/explosion.json -o out/explosion.exr
  echo "setup.sh: rendered out/explosion.exr (preview out/explosion.exr.png)"
fi
