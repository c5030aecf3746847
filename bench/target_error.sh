#!/usr/bin/env bash
# Does --target-error X stop on time? tpde-bench-sweep on the light over a black floor and the
# six-mesh furnace (no smoothing bias at r = 0.025 R) with --direct photons, rounds of 100 k
# photons and targets 0.05, 0.03, 0.02: per target the photons the rounds used, the error they
# predicted (the summary's area-weighted RMS) and the true RMS relative error against the exact
# answer over the same vertices; a target met on time ends with a true error in [0.8 X, 1.0 X].
# Then the same at the defaults (the sphere rule, --direct rays: the shadow rays take their share
# of the target, X / sqrt 2 per side, the discs the rest).
# CSV in build/bench/target_error.csv; --write-docs puts the table into docs/accuracy.md.
#   bash bench/target_error.sh [--seeds K] [--write-docs]
set -euo pipefail
cd "$(dirname "$0")/.."
seeds=2 write_docs=0
while [ $# -gt 0 ]; do
  case "$1" in
    --seeds) seeds=$2; shift 2 ;;
    --write-docs) write_docs=1; shift ;;
    *) echo "unknown argument $1" >&2; exit 2 ;;
  esac
done
[ -x build/tpde-bench-sweep ] || bash scripts/build.sh -DTPDE_BUILD_BENCH=ON
mkdir -p build/bench
: > build/bench/target_error.csv
for direct in photons rays; do
  radii=0.025
  [ "$direct" = rays ] && radii=sphere
  for t in 0.05 0.03 0.02; do
    ./build/tpde-bench-sweep --estimators cpu --radii "$radii" --photons 100000 --seeds "$seeds" --direct "$direct" \
      --samplers sobol --scenes light_over_floor,furnace_box --target "$t" --dir build/bench/target_error \
      | { [ -s build/bench/target_error.csv ] && tail -n +2 || cat; } >> build/bench/target_error.csv
  done
done
/usr/bin/python3 - build/bench/target_error.csv "$seeds" > build/bench/target_error.md <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
print("| scene | run | target | photons used | predicted | true | true / target |")
print("|---|---|---|---|---|---|---|")
for r in rows:
    t, pred, true = float(r["target"]), float(r["predicted"]), float(r["true_rel"])
    run = "--direct photons, r = 0.025 R" if r["rule"] == "fixed" else "defaults (--direct rays, sphere rule)"
    print(f"| {r['scene'].replace('_', ' ')} (seed {r['seed']}) | {run} | {100*t:.0f}% | {int(r['photons_used']):,} | "
          f"{100*pred:.2f}% | {100*true:.2f}% | {true/t:.2f} |")
print()
print(f"Sobol photons, rounds of 100,000 photons; {sys.argv[2]} seeds.")
PY
cat build/bench/target_error.md
if [ "$write_docs" = 1 ]; then
  /usr/bin/python3 bench/write_docs.py build/bench/target_error.md docs/accuracy.md target-error
fi
