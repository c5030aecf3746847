#!/usr/bin/env bash
# Quick start, part two: installs dependencies, builds, and runs every test through ctest.
# Extra arguments go to CMake (CI passes -DTPDE_WERROR=ON -DTPDE_BUILD_BENCH=ON).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh "$@"
export POCL_CACHE_DIR="${POCL_CACHE_DIR:-$PWD/build/pocl-cache}"
mkdir -p "$POCL_CACHE_DIR"
# PoCL is installed by setup.sh: its absence must fail the OpenCL tests, not skip them.
export TPDE_REQUIRE_OPENCL=1
cd build
ctest --output-on-failure --parallel "$(nproc)" --timeout 600
