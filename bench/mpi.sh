#!/usr/bin/env bash
# MPI scale-out benchmark (issue #18): the throughput room (tpde-scene big-room, as
# bench/throughput.sh, r = 0.2) on 1 and 2 ranks of mpirun, each rank with one thread (--threads
# 1), the CPU path, 2 passes in both runs (so both do the same work: one rank runs both passes, or
# each rank one). Prints a Markdown table of wall time, CPU seconds of the whole job (mpirun and
# every rank: what the replicated set-up costs), per-rank trace and estimate seconds and the peak
# resident memory of the largest process. The two PLYs
# must be equal byte for byte (they are compared). Usage: bench/mpi.sh [photons] (default 4.5 M)
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build --target tpde-cl tpde-scene >/dev/null
grep -q '^TPDE_MPI:BOOL=ON' build/CMakeCache.txt || { echo "build/ has no MPI (install libopenmpi-dev: scripts/setup.sh)"; exit 1; }
mkdir -p build/bench
photons="${1:-4500000}"
[ -f build/bench/big-room.obj ] || ./build/tpde-scene big-room build/bench/big-room.obj
export OMPI_MCA_btl_vader_single_copy_mechanism=none
run() {  # ranks
  local t0 t1
  t0=$(date +%s.%N)
  /usr/bin/time -f "%M %U %S" -o "build/bench/mpi-$1.rss" mpirun --allow-run-as-root --oversubscribe -np "$1" \
    ./build/tpde-cl build/bench/big-room.obj -q --device cpu --threads 1 --passes 2 --photons "$photons" \
    --radius 0.2 -o "build/bench/mpi-$1.ply" --stats "build/bench/mpi-$1.json"
  t1=$(date +%s.%N)
  echo "$t0 $t1" > "build/bench/mpi-$1.wall"
}
run 1
run 2
cmp build/bench/mpi-1.ply build/bench/mpi-2.ply && echo "PLYs of 1 and 2 ranks: identical"
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), load $(cut -d' ' -f1-3 /proc/loadavg)"
/usr/bin/python3 - <<'PY'
import json
print("| ranks | photons | segments | vertices | wall s | CPU s (all) | solve s (rank 0) | trace s per rank | estimate s per rank | peak MB (largest process) |")
print("|---|---|---|---|---|---|---|---|---|---|")
for k in [1, 2]:
    s = json.load(open(f"build/bench/mpi-{k}.json"))
    t0, t1 = map(float, open(f"build/bench/mpi-{k}.wall").read().split())
    rss, user, sys = open(f"build/bench/mpi-{k}.rss").read().split()[-3:]
    peak, cpu = int(rss) / 1000, float(user) + float(sys)
    tr = ", ".join(f"{x:.2f}" for x in s["rank_trace_seconds"])
    es = ", ".join(f"{x:.2f}" for x in s["rank_estimate_seconds"])
    print(f"| {s['ranks']} | {s['photons']} | {s['segments']:.3g} | {s['vertices']} | {t1 - t0:.2f} | {cpu:.2f} | {s['total_seconds']:.2f} | {tr} | {es} | {peak:.0f} |")
PY
