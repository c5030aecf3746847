#!/usr/bin/env bash
# Throughput benchmark (issue #5) at the paper's figure-15 scale: tpde-scene big-room (a 20-unit
# room, 240 boxes of very different sizes, ~46,000 vertices), 4.5 M photons, r = 0.2, with no
# --passes or --memory (the plan's own passes) and with --refine none (the paper's fixed mesh, so
# that the runs measure the estimator and not the refinement's added vertices and rounds), on
# the CPU path, PoCL and the photon map. Prints a
# Markdown table of per-phase throughput, the passes chosen and the peak resident memory.
# Usage: bench/throughput.sh [photons]
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh -DTPDE_BUILD_BENCH=ON >/dev/null
export POCL_CACHE_DIR="${POCL_CACHE_DIR:-$PWD/build/pocl-cache}"
mkdir -p "$POCL_CACHE_DIR" build/bench
photons="${1:-4500000}"
./build/tpde-scene big-room build/bench/big-room.obj
run() {  # name, extra options
  /usr/bin/time -f %M -o build/bench/tp-$1.rss ./build/tpde-cl build/bench/big-room.obj -q --photons "$photons" \
    --radius 0.2 --refine none -o build/bench/tp-$1.ply --stats build/bench/tp-$1.json "${@:2}"
}
run cpu --device cpu
run pocl --device pocl
run photonmap --estimator photonmap
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)"
/usr/bin/python3 - <<'PY'
import json
print("| run | vertices | segments | passes | peak MB | traced seg/s | build s | estimate s | candidates/s | hits/s | efficiency | total s |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|")
for name in ["cpu", "pocl", "photonmap"]:
    s = json.load(open(f"build/bench/tp-{name}.json"))
    peak = int(open(f"build/bench/tp-{name}.rss").read().split()[-1]) / 1000
    print(f"| {name} | {s['vertices']} | {s['segments']:.3g} | {s['passes']} | {peak:.0f} | {s['segments']/s['trace_seconds']:.3g} | "
          f"{s['build_seconds']:.2f} | {s['estimate_seconds']:.2f} | {s['candidates']/s['estimate_seconds']:.3g} | "
          f"{s['hits']/s['estimate_seconds']:.3g} | {s['efficiency']:.3f} | {s['total_seconds']:.2f} |")
PY
