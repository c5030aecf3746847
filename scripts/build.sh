#!/usr/bin/env bash
# Configures and builds tpde-cl (Release) into build/. Used by run.sh and test.sh; extra arguments
# go to CMake (e.g. -DTPDE_BUILD_BENCH=ON for the benchmarks, -DTPDE_WERROR=ON as in CI).
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
cmake --build build --parallel
