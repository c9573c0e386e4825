#!/usr/bin/env bash
# Installs the Debian packages the project needs, only those that are missing.
# Never prompts. Usage: scripts/install-deps.sh [--with-paraview]
set -euo pipefail

pkgs=(cmake g++ make pkg-config
      libeigen3-dev libnlopt-cxx-dev libcgal-dev libgmp-dev libmpfr-dev
      libgmsh-dev libhdf5-dev libvtk9-dev
      libgtest-dev libbenchmark-dev libtomlplusplus-dev libcli11-dev
      python3-numpy python3-matplotlib python3-h5py)
if [[ "${1:-}" == "--with-paraview" ]]; then
  pkgs+=(paraview xvfb xauth libgl1-mesa-dri)
fi

missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [[ ${#missing[@]} -eq 0 ]]; then
  echo "install-deps: all ${#pkgs[@]} packages present"
  exit 0
fi

echo "install-deps: installing ${#missing[@]} missing packages: ${missing[*]}"
SUDO=""
if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
