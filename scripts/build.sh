#!/usr/bin/env bash
# Configures and builds tpde-cl (Release) into build/, and installs the Python module where
# python3 imports it from. Used by run.sh and test.sh; extra arguments go to CMake (e.g.
# -DTPDE_BUILD_BENCH=ON for the benchmarks, -DTPDE_WERROR=ON as in CI, -DTPDE_PYTHON=OFF).
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
cmake --build build --parallel
dests=$(cmake -L -N build 2>/dev/null | sed -n 's/^TPDE_PYTHON_INSTALL_DIRS:STRING=//p')
if [ -n "$dests" ]; then
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then
    for d in ${dests//;/ }; do mkdir -p "$d" 2>/dev/null && [ -w "$d" ] || SUDO="sudo"; done
  fi
  $SUDO cmake --install build --component python >/dev/null
  echo "build.sh: the Python module (import tpde) is installed in ${dests//;/ and }"
fi
