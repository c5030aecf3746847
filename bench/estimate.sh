#!/usr/bin/env bash
# Benchmark (issue #3): CPU against PoCL estimation on the Cornell box gridded at 6.3 mm (about
# 50,000 vertices), 1 M photons, same rays and buckets for both. Prints estimate seconds,
# candidates/s, hits/s and efficiency per device. Usage: bench/estimate.sh [extra options]
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh -DTPDE_BUILD_BENCH=ON >/dev/null
export POCL_CACHE_DIR="${POCL_CACHE_DIR:-$PWD/build/pocl-cache}"
mkdir -p "$POCL_CACHE_DIR"
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)"
mkdir -p build/bench
./build/tpde-scene cornell-box build/bench/cornell-50k.obj --cell 6.3
./build/tpde-bench-estimate build/bench/cornell-50k.obj --photons 1000000 --repeat 3 "$@"
