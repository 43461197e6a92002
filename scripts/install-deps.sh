#!/usr/bin/env bash
# Install every Debian 12 package rubble needs to build, test and plot.
# Idempotent: packages already installed are left alone; nothing is downloaded
# but Debian packages. Uses sudo only when not run as root.
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config git clang-format
  libpetsc-real-dev libopenmpi-dev openmpi-bin
  libeigen3-dev
  libgmsh-dev
  libcgal-dev libgmp-dev libmpfr-dev
  libhdf5-openmpi-dev
  libvtk9-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libtomlplusplus-dev
  libcli11-dev
  nlohmann-json3-dev
  python3 python3-matplotlib python3-numpy python3-vtk9 xvfb xauth
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "install-deps: done"
