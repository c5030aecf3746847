#!/usr/bin/env bash
# Accuracy table (issue #4): bias by region on closed rooms and error on small objects, for tpde
# with its corrections on and off and for the photon map. Usage: bench/accuracy.sh [--photons N]
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh -DTPDE_BUILD_BENCH=ON >/dev/null
./build/tpde-bench-accuracy "$@"
