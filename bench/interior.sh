#!/usr/bin/env bash
# Interior speed and memory at defaults: a generated furnished interior of about 340 k sample
# vertices (tpde-scene furnished-room --tables 10 --chairs-per-side 6 --segments 24: 131 k
# vertices as written), the figure-15 throughput room at 4.5 M photons with the refinement on,
# and every shared scene with a light (Sponza and Sibenik under README's sky and sun), each on the
# CPU path and PoCL. Prints per run the sample vertices, wall seconds and peak resident memory
# (GNU time), the shares of the run that the crease probes and the refinement take (--stats), and
# PoCL's wall time over the CPU path's; --write-docs puts the table into docs/performance.md
# between its interior markers. Usage: bench/interior.sh [--scenes "a b"] [--write-docs]
set -euo pipefail
cd "$(dirname "$0")/.."
scenes="" write_docs=0
while [ $# -gt 0 ]; do
  case "$1" in
    --scenes) scenes=$2; shift 2 ;;
    --write-docs) write_docs=1; shift ;;
    *) echo "unknown argument $1" >&2; exit 2 ;;
  esac
done
bash scripts/build.sh -DTPDE_BUILD_BENCH=ON >/dev/null
export POCL_CACHE_DIR="${POCL_CACHE_DIR:-$PWD/build/pocl-cache}"
mkdir -p "$POCL_CACHE_DIR" build/bench/interior
work=build/bench/interior
./build/tpde-scene furnished-room --tables 10 --chairs-per-side 6 --segments 24 "$work/furnished-340k.obj" >/dev/null
./build/tpde-scene big-room "$work/big-room.obj" >/dev/null
S=../shared/scenes
DAY="--sky 1,1,1 --sun 0.3,1,0.2:20,19,17"
declare -A SCENE=(
  [furnished-340k]="$work/furnished-340k.obj"
  [big-room-4.5M]="$work/big-room.obj --photons 4500000"
  [cornell-original]="$S/cornell-box-original/CornellBox-Original.obj"
  [cornell-sphere]="$S/cornell-box-sphere/CornellBox-Sphere.obj"
  [mori-knob]="$S/mori-knob/testObj.obj"
  [sponza]="$S/sponza/sponza.obj $DAY"
  [sibenik]="$S/sibenik/sibenik.obj $DAY")
order=(furnished-340k big-room-4.5M cornell-original cornell-sphere mori-knob sponza sibenik)
[ -n "$scenes" ] && read -r -a order <<<"$scenes"
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)"
: >"$work/runs.txt"
for name in "${order[@]}"; do
  read -r -a args <<<"${SCENE[$name]}"
  [ -f "${args[0]}" ] || { echo "skipping $name: ${args[0]} not found" >&2; continue; }
  for dev in cpu pocl; do
    /usr/bin/time -f "%e %M" -o "$work/time.txt" ./build/tpde-cl "${args[@]}" --device "$dev" -q \
      -o "$work/$name-$dev.ply" --stats "$work/$name-$dev.json"
    echo "$name $dev $(cat "$work/time.txt")" >>"$work/runs.txt"
  done
done
/usr/bin/python3 - "$work" >"$work/table.md" <<'PY'
import json, sys
work = sys.argv[1]
runs = {}
for line in open(f"{work}/runs.txt"):
    name, dev, wall, kb = line.split()
    runs.setdefault(name, {})[dev] = (float(wall), int(kb) / 1024)
print("| scene | vertices | device | wall s | peak MB | crease probes | refinement | PoCL / CPU |")
print("|---|---|---|---|---|---|---|---|")
for name, r in runs.items():
    for dev in ("cpu", "pocl"):
        if dev not in r: continue
        st = json.load(open(f"{work}/{name}-{dev}.json"))
        t = st["total_seconds"]
        ratio = f"{r['pocl'][0] / r['cpu'][0]:.2f}" if dev == "pocl" and "cpu" in r else ""
        print(f"| {name} | {st['vertices']} | {'CPU path' if dev == 'cpu' else 'PoCL'} | {r[dev][0]:.2f} | "
              f"{r[dev][1]:.0f} | {100 * st['clip_seconds'] / t:.0f}% | {100 * st['refine_seconds'] / t:.0f}% | {ratio} |")
PY
cat "$work/table.md"
if [ "$write_docs" = 1 ]; then
  /usr/bin/python3 bench/write_docs.py "$work/table.md" docs/performance.md interior
fi
