#!/usr/bin/env bash
# What light groups and spherical harmonics cost: every shared scene with a light (Sponza and
# Sibenik under README's sky and sun), the generated furnished room (two lamps) and Sponza with two
# materials lit besides (four groups, by material), solved at defaults on the CPU path plain, with
# `--groups emitters`, and with `--groups emitters --sh`, three times each in turn (the VM's times
# vary by a quarter or more from run to run: the fastest counts), then the grouped result re-lit
# (`tpde-cl relight`, every group scaled). Prints per scene
# the groups, wall seconds and peak resident memory (GNU time) of each, the share the groups and
# the SH add, and the re-mix's wall seconds; --write-docs puts the table into docs/performance.md
# between its light-groups markers.
# Usage: bench/light_groups.sh [--scenes "a b"] [--write-docs]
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
work=build/bench/light-groups
mkdir -p "$work"
./build/tpde-scene furnished-room "$work/furnished-room.obj" >/dev/null
S=../shared/scenes
DAY="--sky 1,1,1 --sun 0.3,1,0.2:20,19,17"
declare -A SCENE=(
  [cornell-original]="$S/cornell-box-original/CornellBox-Original.obj"
  [cornell-sphere]="$S/cornell-box-sphere/CornellBox-Sphere.obj"
  [mori-knob]="$S/mori-knob/testObj.obj"
  [sponza]="$S/sponza/sponza.obj $DAY"
  [sibenik]="$S/sibenik/sibenik.obj $DAY"
  [furnished-room]="$work/furnished-room.obj"
  [sponza-4-groups]="$S/sponza/sponza.obj $DAY --emit sp_02_reljef=2,2,2 --emit sp_00_vrata_krug=3,2,1")
# Sponza with two of its materials made lamps beside the sky and the sun: four groups, by material.
declare -A GROUP_SPEC=([sponza-4-groups]=materials)
order=(cornell-original cornell-sphere mori-knob sponza sibenik furnished-room sponza-4-groups)
[ -n "$scenes" ] && read -r -a order <<<"$scenes"
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)"
: >"$work/runs.txt"
for name in "${order[@]}"; do
  read -r -a args <<<"${SCENE[$name]}"
  [ -f "${args[0]}" ] || { echo "skipping $name: ${args[0]} not found" >&2; continue; }
  for cfg in plain groups sh plain groups sh plain groups sh; do
    extra=()
    spec=${GROUP_SPEC[$name]:-emitters}
    [ "$cfg" = groups ] && extra=(--groups "$spec")
    [ "$cfg" = sh ] && extra=(--groups "$spec" --sh)
    /usr/bin/time -f "%e %M" -o "$work/time.txt" ./build/tpde-cl "${args[@]}" "${extra[@]}" --device cpu -q \
      -o "$work/$name-$cfg.ply" --stats "$work/$name-$cfg.json"
    echo "$name $cfg $(cat "$work/time.txt")" >>"$work/runs.txt"
  done
  scales=$(python3 -c "import json,sys; print(' '.join(f'--scale {g}=0.5' for g in json.load(open(sys.argv[1]))['light_groups']))" \
    "$work/$name-groups.json")
  # shellcheck disable=SC2086
  /usr/bin/time -f "%e %M" -o "$work/time.txt" ./build/tpde-cl relight "$work/$name-groups.ply" $scales -q \
    -o "$work/$name-relit.ply"
  echo "$name relight $(cat "$work/time.txt")" >>"$work/runs.txt"
done
/usr/bin/python3 - "$work" >"$work/table.md" <<'PY'
import json, sys
work = sys.argv[1]
runs = {}
for line in open(f"{work}/runs.txt"):
    name, cfg, wall, kb = line.split()
    old = runs.setdefault(name, {}).get(cfg)
    now = (float(wall), int(kb) / 1024)
    runs[name][cfg] = now if old is None else (min(old[0], now[0]), max(old[1], now[1]))
print("| scene | vertices | groups | wall s | with groups | added | + SH | added | peak MB | with groups | + SH | relight s |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|")
for name, r in runs.items():
    st = json.load(open(f"{work}/{name}-groups.json"))
    (w0, m0), (w1, m1), (w2, m2) = r["plain"], r["groups"], r["sh"]
    print(f"| {name} | {st['vertices']} | {', '.join(st['light_groups'])} | {w0:.2f} | {w1:.2f} | "
          f"{100 * (w1 / w0 - 1):+.0f}% | {w2:.2f} | {100 * (w2 / w0 - 1):+.0f}% | {m0:.0f} | {m1:.0f} | {m2:.0f} | "
          f"{r['relight'][0]:.2f} |")
PY
cat "$work/table.md"
if [ "$write_docs" = 1 ]; then
  /usr/bin/python3 bench/write_docs.py "$work/table.md" docs/performance.md light-groups
fi
