#!/usr/bin/env bash
# Real scenes nobody on this project wrote (../shared/scenes): per-phase times of a default run of
# each scene that has a light (the McGuire Cornell boxes, the Mori knob; Sponza and Sibenik under a
# sky and sun when tpde-cl has --sky), on the CPU path and PoCL. Prints one Markdown row per run from
# the --stats JSON, with the disc radii (median and range), the vertices' relative standard errors
# (median, 90th percentile) and the pilot's radius choice; JSON files in build/bench/real/.
# Usage: bench/real_scenes.sh [photons] [devices] [more tpde-cl options, e.g. "--radius-rule sphere"]
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh -DTPDE_BUILD_BENCH=ON >/dev/null
export POCL_CACHE_DIR="${POCL_CACHE_DIR:-$PWD/build/pocl-cache}"
mkdir -p "$POCL_CACHE_DIR" build/bench/real
photons="${1:-1000000}"
devices="${2:-cpu pocl}"
options="${3:-}"
S=../shared/scenes
[ -d "$S" ] || { echo "no ../shared/scenes: nothing to run"; exit 0; }
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs); $photons photons"
runs=(
  "cornell-original|$S/cornell-box-original/CornellBox-Original.obj|"
  "cornell-sphere|$S/cornell-box-sphere/CornellBox-Sphere.obj|"
  "mori-knob|$S/mori-knob/testObj.obj|"
)
if ./build/tpde-cl --help | grep -q -- '--sky'; then
  runs+=("sponza|$S/sponza/sponza.obj|--sky 1,1,1 --sun 0.3,1,0.2:20,19,17"
         "sibenik|$S/sibenik/sibenik.obj|--sky 1,1,1 --sun 0.3,1,0.2:20,19,17")
fi
echo "| scene | device | vertices | segments | total s | trace s | pilot s | clip s | buckets s | pairing s | estimate s | clip share | radius: median (range) | stderr p50 | p90 | radius s | refine s |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
for r in "${runs[@]}"; do
  IFS='|' read -r name obj extra <<<"$r"
  for dev in $devices; do
    json=build/bench/real/$name-$dev.json
    # shellcheck disable=SC2086
    ./build/tpde-cl "$obj" --device "$dev" --photons "$photons" -q $extra $options -o build/bench/real/$name.ply --stats "$json"
    /usr/bin/python3 - "$json" "$name" "$dev" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
f = lambda k: f"{j[k]:.2f}"
print(f"| {sys.argv[2]} | {sys.argv[3]} | {j['vertices']} | {j['segments']} | {f('total_seconds')} | {f('trace_seconds')} | "
      f"{f('pilot_seconds')} | {f('clip_seconds')} | {f('bucket_seconds')} | {f('pair_seconds')} | {f('estimate_seconds')} | "
      f"{100 * j['clip_seconds'] / j['total_seconds']:.1f}% | {j['radius']:.3g} ({j['radius_min']:.3g}–{j['radius_max']:.3g}) | "
      f"{100 * j['relative_stderr']['p50']:.1f}% | {100 * j['relative_stderr']['p90']:.1f}% | {f('radius_seconds')} | "
      f"{f('refine_seconds')} |")
PY
  done
done
