#!/usr/bin/env bash
# The real-scene error table: every shared scene with a light (Sponza and Sibenik under README's
# sky and sun) and the generated furnished room, solved by tpde-cl in each configuration and
# measured against the reference path tracer by tpde-bench-real (bench/real_accuracy_bench.cpp:
# random surface points, both sides, interpolated from the result mesh). Prints a Markdown table
# and, with --write-docs, puts it into docs/accuracy.md between its real-accuracy markers and
# README's results table (bench/readme_results.py, which needs the five default configurations).
#
#   bash bench/real_accuracy.sh [--points N] [--paths N] [--configs "NAME=FLAGS|..."] [--scenes "a b"] [--write-docs]
#
# Wall time and peak memory are tpde-cl's own (GNU time), on the CPU device so that the figures
# do not depend on PoCL's kernel cache.
set -euo pipefail
cd "$(dirname "$0")/.."
points=3000 paths=2048 write_docs=0 scenes="" configs=""
while [ $# -gt 0 ]; do
  case "$1" in
    --points) points=$2; shift 2 ;;
    --paths) paths=$2; shift 2 ;;
    --configs) configs=$2; shift 2 ;;
    --scenes) scenes=$2; shift 2 ;;
    --write-docs) write_docs=1; shift ;;
    *) echo "unknown argument $1" >&2; exit 2 ;;
  esac
done
[ -x build/tpde-bench-real ] || bash scripts/build.sh -DTPDE_BUILD_BENCH=ON
S=../shared/scenes
work=build/bench-real
mkdir -p "$work"
./build/tpde-scene furnished-room "$work/furnished-room.obj"
DAY="--sky 1,1,1 --sun 0.3,1,0.2:20,19,17"
declare -A SCENE=(
  [cornell-original]="$S/cornell-box-original/CornellBox-Original.obj"
  [cornell-sphere]="$S/cornell-box-sphere/CornellBox-Sphere.obj"
  [mori-knob]="$S/mori-knob/testObj.obj"
  [sponza]="$S/sponza/sponza.obj $DAY"
  [sibenik]="$S/sibenik/sibenik.obj $DAY"
  [furnished-room]="$work/furnished-room.obj")
order=(cornell-original cornell-sphere mori-knob sponza sibenik furnished-room)
[ -n "$scenes" ] && read -r -a order <<<"$scenes"
[ -n "$configs" ] ||
  configs="defaults=|pilot radius=--radius-rule pilot|direct photons=--direct photons|no contact split=--no-contact-split|moment fit=--moment-fit"
IFS='|' read -r -a config_list <<<"$configs"

pct() { python3 -c "import sys; print(f'{100*float(sys.argv[1]):.1f}')" "$1"; }
rows=()
: >"$work/results.jsonl"
for name in "${order[@]}"; do
  read -r -a scene_args <<<"${SCENE[$name]}"
  [ -f "${scene_args[0]}" ] || { echo "skipping $name: ${scene_args[0]} not found" >&2; continue; }
  for c in "${config_list[@]}"; do
    label=${c%%=*} flags=${c#*=}
    read -r -a flag_args <<<"$flags"
    out="$work/$name-${label// /_}.ply"
    /usr/bin/time -f "%e %M" -o "$work/time.txt" ./build/tpde-cl "${scene_args[@]}" "${flag_args[@]}" --device cpu -q \
      -o "$out" --stats "${out%.ply}.json"
    read -r wall kb <"$work/time.txt"
    json=$(./build/tpde-bench-real --result "$out" --points "$points" --paths "$paths" --wall "$wall" \
      --cache "$work/cache" --label "$name: $label" -- "${scene_args[@]}" "${flag_args[@]}")
    echo "$json" | python3 -c "import sys,json; d=json.loads(sys.stdin.read()); d['peak_mb']=$kb/1024; \
st=json.load(open('${out%.ply}.json')); d.update({k: st[k] for k in ('direct_seconds', 'refine_seconds', 'total_seconds')}); \
print(json.dumps(d))" >>"$work/results.jsonl"
    echo "$name / $label: wall $wall s" >&2
  done
done
python3 - "$work/results.jsonl" "$points" "$paths" >"$work/table.md" <<'EOF'
import json, sys
rows = [json.loads(l) for l in open(sys.argv[1])]
p = lambda x: f"{100 * x:.1f}"
print("| scene: run | wall s (direct, refinement) | peak MB | vertices | seen | at vertices | mesh | bias | floor seen | floor contacts | equal-time PT seen (paths) | peak / reference max | brightest 16 / their reference | within 1 / 2 bars |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
for d in rows:
    a, f, c = d["all"], d["floor"], d["contact"]
    print(f"| {d['label']} | {d['wall_seconds']:.1f} ({d['direct_seconds']:.1f}, {d['refine_seconds']:.1f}) | {d['peak_mb']:.0f} | {d['vertices']} | {p(a['seen'])}% | "
          f"{p(a['vertices'])}% | {p(a['mesh'])}% | {p(a['bias']):s}% | {p(f['seen'])}% | {p(c['seen'])}% | "
          f"{p(a['path_tracer'])}% ({d['path_tracer_paths']}) | {d['peak_ratio']:.2f} | {d['top_ratio']:.2f} | "
          f"{p(d['coverage']['within1'])}% / {p(d['coverage']['within2'])}% |")
noise = max(d["all"]["reference_noise"] for d in rows) if rows else 0
print()
print(f"Relative L1 errors of luminance over {sys.argv[2]} random surface points (both sides of each), "
      f"against {sys.argv[3]} reference paths per point; the reference's own noise is at most {p(noise)}% of that sum.")
EOF
cat "$work/table.md"
if [ "$write_docs" = 1 ]; then
  /usr/bin/python3 bench/write_docs.py "$work/table.md" docs/accuracy.md real-accuracy
  /usr/bin/python3 bench/readme_results.py "$work/results.jsonl" README.md
fi
