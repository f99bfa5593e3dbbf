#!/usr/bin/env bash
# Installs every Debian package ember needs to build, test and render, on Debian 12.
# Mesa (lavapipe) comes from bookworm-backports: Debian 12's own Mesa 22.3 silently
# truncates long shader loops (see docs/lavapipe.md). Idempotent; run as root or via sudo.
set -euo pipefail

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive

# Add a bookworm-backports source derived from the machine's own Debian source
# (same mirror, same keyring), unless one exists already.
add_backports() {
  if grep -rqs "bookworm-backports" /etc/apt/sources.list /etc/apt/sources.list.d/ 2>/dev/null; then
    return
  fi
  local deb822=/etc/apt/sources.list.d/debian.sources
  if [ -f "$deb822" ]; then
    # Copy the first stanza whose suites include plain "bookworm", with its suite changed.
    awk -v RS= -v ORS='\n\n' '/Suites:[^\n]*bookworm( |\n|$)/ && !/security/ {
          sub(/Suites:[^\n]*/, "Suites: bookworm-backports"); print; exit }' "$deb822" \
      | $SUDO tee /etc/apt/sources.list.d/ember-backports.sources >/dev/null
  else
    grep -hE '^deb .* bookworm( |$).*main' /etc/apt/sources.list | grep -v security | head -n 1 \
      | sed -E 's/ bookworm( |$)/ bookworm-backports\1/' \
      | $SUDO tee /etc/apt/sources.list.d/ember-backports.list >/dev/null
  fi
  if ! grep -rqs "bookworm-backports" /etc/apt/sources.list.d/; then
    echo "install-deps.sh: could not derive a bookworm-backports source from /etc/apt" >&2
    exit 1
  fi
}

add_backports
$SUDO apt-get update -q

# colord-data: the CIE 1931 colour matching functions pbrt's blackbody law integrates against
# (src/volume/emission/cie_1931.h).
$SUDO apt-get install -y -q --no-install-recommends \
  build-essential cmake ninja-build pkg-config git \
  libvulkan-dev vulkan-validationlayers glslang-tools spirv-tools vulkan-tools \
  libopenvdb-dev libboost-iostreams-dev libtbb-dev libblosc-dev zlib1g-dev \
  libopenimageio-dev openimageio-tools \
  libglm-dev libgtest-dev libgmock-dev googletest \
  nlohmann-json3-dev libcli11-dev libfmt-dev libxxhash-dev \
  python3 python3-numpy python3-matplotlib colord-data \
  slurmctld slurmd slurm-client

# Mesa 25 lavapipe and the libdrm it is built against, from backports.
$SUDO apt-get install -y -q --no-install-recommends -t bookworm-backports \
  mesa-vulkan-drivers libdrm2 libdrm-amdgpu1

# Blender (Cycles, the add-on's tests), after Mesa 25 so that its GL libraries follow the same Mesa.
$SUDO apt-get install -y -q --no-install-recommends blender

echo "install-deps.sh: done ($(dpkg-query -W -f='${Version}' mesa-vulkan-drivers) mesa-vulkan-drivers)"
