#!/usr/bin/env bash
# Are the error bars honest? tpde-bench-sweep on the four exact scenes at 1 M photons, a fixed
# radius and the default rule, with independent photons (random), Sobol photons in 4 independently
# scrambled passes (sobol, the default), in 8 (sobol:8) and in one scramble (sobol:1, --replicates 1), the direct
# light from the discs (--direct photons) so that the photons' bars are the whole error bars. Prints
# the true RMS error and the fractions of vertices within 1 and 2 standard errors of the exact
# answer (honest: 68.3% and 95.4%), averaged over the seeds. The light over the floor and the
# furnace have no smoothing bias at these radii; the small squares and the low occluder do, and the
# noise-only bars do not cover it. Then the defaults (Sobol photons, --direct rays), whose bars
# add the shadow rays' own. CSV in build/bench/stderr.csv. With --write-docs the table
# goes into docs/accuracy.md between its stderr markers.
#   bash bench/stderr.sh [--photons N] [--seeds K] [--write-docs]
set -euo pipefail
cd "$(dirname "$0")/.."
photons=1000000 seeds=2 write_docs=0
while [ $# -gt 0 ]; do
  case "$1" in
    --photons) photons=$2; shift 2 ;;
    --seeds) seeds=$2; shift 2 ;;
    --write-docs) write_docs=1; shift ;;
    *) echo "unknown argument $1" >&2; exit 2 ;;
  esac
done
[ -x build/tpde-bench-sweep ] || bash scripts/build.sh -DTPDE_BUILD_BENCH=ON
mkdir -p build/bench
./build/tpde-bench-sweep --estimators cpu --radii 0.025,sphere --photons "$photons" --seeds "$seeds" --direct photons \
  --samplers random,sobol,sobol:8,sobol:1 --dir build/bench/stderr > build/bench/stderr.csv
./build/tpde-bench-sweep --estimators cpu --radii 0.025,sphere --photons "$photons" --seeds "$seeds" --direct rays \
  --samplers sobol --dir build/bench/stderr-rays | tail -n +2 | sed 's/,sobol,/,sobol+rays,/' >> build/bench/stderr.csv
/usr/bin/python3 - build/bench/stderr.csv "$photons" "$seeds" > build/bench/stderr.md <<'PY'
import csv, math, sys
from collections import defaultdict
rows = defaultdict(list)
for r in csv.DictReader(open(sys.argv[1])):
    rule = "r = 0.025 R" if r["rule"] == "fixed" else "sphere rule"
    rows[(r["scene"], rule, r["sampler"])].append(r)
names = {"random": "random", "sobol": "sobol (4 scrambles)", "sobol:8": "sobol:8", "sobol:1": "sobol:1 (one scramble)",
         "sobol+rays": "**defaults**: sobol, --direct rays"}
print("| scene | radius | sampler | RMS error | within 1 bar | within 2 bars | noise bars alone: 1 | 2 |")
print("|---|---|---|---|---|---|---|---|")
for (scene, rule, sampler), rs in rows.items():
    mean = lambda k: sum(float(r[k]) for r in rs) / len(rs)
    rms = math.sqrt(sum(float(r["rel_rms"]) ** 2 for r in rs) / len(rs))
    print(f"| {scene.replace('_', ' ')} | {rule} | {names.get(sampler, sampler)} | {100*rms:.2f}% | "
          f"{100*mean('within1'):.1f}% | {100*mean('within2'):.1f}% | {100*mean('noise1'):.1f}% | {100*mean('noise2'):.1f}% |")
print()
print(f"{sys.argv[2]} photons, --direct photons but the defaults' rows (--direct rays, 16 shadow-ray samples or more), "
      f"{sys.argv[3]} seeds each (RMS over the seeds; fractions averaged); honest bars give 68.3% and 95.4%.")
PY
cat build/bench/stderr.md
if [ "$write_docs" = 1 ]; then
  /usr/bin/python3 bench/write_docs.py build/bench/stderr.md docs/accuracy.md stderr
fi
