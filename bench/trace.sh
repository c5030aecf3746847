#!/usr/bin/env bash
# Where tracing time goes (issue #5): tpde-bench-trace on the throughput room (1.5 M photons, one
# of bench/throughput.sh's passes) and on the bundled Cornell box (1 M photons): tracing, the
# two-hit queries alone and Embree's plain nearest-hit traversal on the same rays.
# Usage: bench/trace.sh
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh -DTPDE_BUILD_BENCH=ON >/dev/null
mkdir -p build/bench
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)"
./build/tpde-scene big-room build/bench/big-room.obj
./build/tpde-bench-trace build/bench/big-room.obj --photons 1500000
./build/tpde-bench-trace scenes/cornell-box.obj --photons 1000000
