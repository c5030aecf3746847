#!/usr/bin/env bash
# Run time against error (issue #5): tpde-bench-sweep over the four exact scenes, photon counts,
# radii (fixed, the per-vertex default "auto" and the scene-wide "sphere" rule), Sobol photons, and seeds for tpde on the CPU and the photon map (every radius) and tpde on PoCL (four
# radii: its errors equal the CPU path's, only its times differ), then the PNG plot, the radius
# rule fit and the default-against-best table. Writes build/bench/sweep.csv and docs/sweep.png.
# Usage: bench/sweep.sh
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh -DTPDE_BUILD_BENCH=ON >/dev/null
export POCL_CACHE_DIR="${POCL_CACHE_DIR:-$PWD/build/pocl-cache}"
mkdir -p "$POCL_CACHE_DIR" build/bench docs
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)"
radii=0.01,0.014,0.02,0.028,0.04,0.057,0.08,0.113,auto,sphere
./build/tpde-bench-sweep --estimators cpu,photonmap --samplers sobol --radii "$radii" > build/bench/sweep.csv
./build/tpde-bench-sweep --estimators pocl --samplers sobol --radii 0.02,0.04,0.08,auto | tail -n +2 >> build/bench/sweep.csv
/usr/bin/python3 bench/plot_sweep.py build/bench/sweep.csv docs/sweep
