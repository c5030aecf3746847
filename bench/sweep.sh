#!/usr/bin/env bash
# Run time against error (issue #5): tpde-bench-sweep over photon counts, radii, estimators
# (tpde on the CPU, tpde on PoCL, photon map) and seeds on the exact scenes, then a PNG plot and
# the best radius per photon count. Writes build/bench/sweep.csv and docs/sweep.png.
# Usage: bench/sweep.sh [tpde-bench-sweep options]
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh >/dev/null
export POCL_CACHE_DIR="${POCL_CACHE_DIR:-$PWD/build/pocl-cache}"
mkdir -p "$POCL_CACHE_DIR" build/bench docs
./build/tpde-bench-sweep "$@" > build/bench/sweep.csv
/usr/bin/python3 bench/plot_sweep.py build/bench/sweep.csv docs/sweep
