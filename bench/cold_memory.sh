#!/usr/bin/env bash
# First runs after an idle pause against runs back to back: on this project's VMs the host takes
# back memory a few seconds after the guest frees it, so a fresh process's first touch of its
# arrays (the buckets above all) is slower after a pause (docs/performance.md, Cold memory).
# Runs the throughput room (4.5 M photons, r = 0.2, --refine none) and the 254 k-vertex Sponza
# (../shared, skipped when absent) on the CPU path, each after `sleep PAUSE` and then at once
# again, and prints wall, solve, bucket and estimate seconds per run.
# Usage: bench/cold_memory.sh [pause seconds, default 8] [repeats, default 2]
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh -DTPDE_BUILD_BENCH=ON >/dev/null
mkdir -p build/bench
pause="${1:-8}"
repeats="${2:-2}"
./build/tpde-scene big-room build/bench/big-room.obj
runs=("room|build/bench/big-room.obj --photons 4500000 --radius 0.2 --refine none")
sponza=../shared/scenes/sponza/sponza.obj
if [ -f "$sponza" ]; then
  runs+=("sponza-254k|$sponza --sky 1,1,1 --sun 0.3,1,0.2:20,19,17 --max-edge 0.6 --photons 1000000")
fi
echo "| scene | run | wall s | solve s | bucket s | estimate s |"
echo "|---|---|---|---|---|---|"
for rep in $(seq "$repeats"); do
  for entry in "${runs[@]}"; do
    name="${entry%%|*}"
    read -r -a args <<<"${entry#*|}"
    for when in "after ${pause} s idle" "back to back"; do
      [ "$when" = "back to back" ] || sleep "$pause"
      /usr/bin/time -f %e -o build/bench/cold.time ./build/tpde-cl "${args[@]}" --device cpu -q \
        -o build/bench/cold.ply --stats build/bench/cold.json 2>build/bench/cold.log
      /usr/bin/python3 - "$name" "$when" <<'PY'
import json, sys
s = json.load(open("build/bench/cold.json"))
wall = open("build/bench/cold.time").read().split()[-1]
print(f"| {sys.argv[1]} | {sys.argv[2]} | {wall} | {s['total_seconds']:.2f} | {s['bucket_seconds']:.2f} | {s['estimate_seconds']:.2f} |")
PY
    done
  done
done
