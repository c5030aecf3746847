#!/usr/bin/env bash
# Installs every build and test dependency of tpde-cl from Debian 12's archive.
# Safe to run twice: apt-get skips what is already installed.
set -euo pipefail
PKGS=(
  cmake g++ ninja-build pkg-config
  libembree-dev libtbb-dev libcli11-dev libtinyobjloader-dev
  libgtest-dev libgmock-dev
  pocl-opencl-icd ocl-icd-opencl-dev opencl-clhpp-headers opencl-c-headers clinfo
  libnanoflann-dev nlohmann-json3-dev libpng-dev libstb-dev libtinygltf-dev libopenexr-dev
  python3 python3-matplotlib python3-numpy time
  python3-dev pybind11-dev python3-pytest
  clang clang-format libclang-rt-14-dev
  libopenmpi-dev openmpi-bin
)
missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
