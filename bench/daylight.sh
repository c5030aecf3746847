#!/usr/bin/env bash
# Daylight benchmark (issue #14): the shared Sponza atrium (open roof) and Sibenik cathedral
# (lit through its glass windows), textured, under a sky and a sun, on the CPU path and PoCL.
# Prints a Markdown table of per-phase times from each run's --stats, and each run's wall time
# (loading the OBJ and its textures and writing the PLY included). Skips a scene that is
# absent from ../shared/scenes. About 2 minutes on 2 cores with the default 1 M photons.
# Usage: bench/daylight.sh [photons]
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh -DTPDE_BUILD_BENCH=ON >/dev/null
export POCL_CACHE_DIR="${POCL_CACHE_DIR:-$PWD/build/pocl-cache}"
mkdir -p "$POCL_CACHE_DIR" build/bench
photons="${1:-1000000}"
S=../shared/scenes
declare -A SCENE=([sponza]=$S/sponza/sponza.obj [sibenik]=$S/sibenik/sibenik.obj)
declare -A SUN=([sponza]="0.5,1,0.08:30,28,24" [sibenik]="0.3,0.6,0.75:40,37,32")
runs=()
for name in sponza sibenik; do
  [ -f "${SCENE[$name]}" ] || { echo "skipping $name: ${SCENE[$name]} not found" >&2; continue; }
  for dev in cpu pocl; do
    t0=$(date +%s.%N)
    ./build/tpde-cl "${SCENE[$name]}" -q --device $dev --photons "$photons" --sky 1,1.05,1.15 --sun "${SUN[$name]}" \
      -o build/bench/day-$name-$dev.ply --stats build/bench/day-$name-$dev.json 2>/dev/null
    python3 -c "import sys; print(float(sys.argv[1]) - float(sys.argv[2]))" "$(date +%s.%N)" "$t0" > build/bench/day-$name-$dev.wall
    runs+=("$name-$dev")
  done
done
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)"
/usr/bin/python3 - "${runs[@]}" <<'PY'
import json, sys
print("| run | vertices | photons | missed the scene | segments | trace s | build s | estimate s | solve s | wall s | hits |")
print("|---|---|---|---|---|---|---|---|---|---|---|")
for run in sys.argv[1:]:
    s = json.load(open(f"build/bench/day-{run}.json"))
    print(f"| {run} | {s['vertices']} | {s['photons']:.3g} | {s['distant_missed_photons'] / s['distant_photons']:.0%} | "
          f"{s['segments']:.3g} | {s['trace_seconds']:.2f} | {s['build_seconds']:.2f} | {s['estimate_seconds']:.2f} | "
          f"{s['total_seconds']:.2f} | {float(open(f'build/bench/day-{run}.wall').read()):.1f} | {s['hits']:.3g} |")
PY
