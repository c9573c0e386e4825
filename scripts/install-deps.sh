#!/usr/bin/env bash
# Installs the Debian packages the project needs, only those that are missing.
# Never prompts. Usage: scripts/install-deps.sh [--with-paraview] [--with-clang]
set -euo pipefail

pkgs=(cmake g++ make pkg-config
      libeigen3-dev libnlopt-cxx-dev libcgal-dev libgmp-dev libmpfr-dev
      libgmsh-dev libhdf5-dev libvtk9-dev
      libgtest-dev libbenchmark-dev libtomlplusplus-dev libcli11-dev
      python3-numpy python3-scipy python3-matplotlib python3-h5py python3-vtk9
      mkdocs)  # the documentation site (mkdocs.yml; ctest label docs)
with_paraview=0
for opt in "$@"; do
  case $opt in
    --with-paraview)
      with_paraview=1
      pkgs+=(paraview xvfb xauth libgl1-mesa-dri ffmpeg)
      ;;
    --with-clang) pkgs+=(clang libclang-rt-14-dev libomp-dev) ;;  # libFuzzer, sanitizers, OpenMP for clang
    *) echo "install-deps: unknown option '$opt' (--with-paraview, --with-clang)" >&2; exit 2 ;;
  esac
done

SUDO=""
if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi

missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [[ ${#missing[@]} -eq 0 ]]; then
  echo "install-deps: all ${#pkgs[@]} packages present"
else
echo "install-deps: installing ${#missing[@]} missing packages: ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

# paraview.simple for pvbatch: python3-paraview conflicts with libvtk9-dev, so it is unpacked
# (not installed) into build/paraview-python (../shared/spec/DEPENDENCIES.md).
if [[ $with_paraview -eq 1 ]]; then
  here=$(cd "$(dirname "$0")/.." && pwd)
  dest="$here/build/paraview-python"
  if [[ ! -d "$dest/usr/lib/python3/dist-packages/paraview" ]]; then
    mkdir -p "$dest" && tmp=$(mktemp -d)
    (cd "$tmp" && apt-get download python3-paraview >/dev/null 2>&1 || { $SUDO apt-get update -q && apt-get download python3-paraview; })
    dpkg -x "$tmp"/python3-paraview_*.deb "$dest"
    rm -rf "$tmp"
    echo "install-deps: paraview.simple unpacked into $dest"
  fi
fi
