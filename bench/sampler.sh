#!/usr/bin/env bash
# Photon samplers at equal photon count (issue #15): tpde-bench-sweep on the four exact scenes with
# the scene-wide radius rule (--radius-rule sphere) and the direct light from the discs (--direct photons),
# --sampler random against sobol, several seeds each; prints the mean relative
# RMS error per scene, photon count and sampler, and the ratio sobol / random. CSV in
# build/bench/sampler.csv. Usage: bench/sampler.sh [PHOTONS (comma-separated)] [SEEDS]
set -euo pipefail
cd "$(dirname "$0")/.."
photons="${1:-100000,1000000}"
seeds="${2:-4}"
cmake --build build --target tpde-bench-sweep >/dev/null
mkdir -p build/bench
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)"
./build/tpde-bench-sweep --estimators cpu --radii sphere --photons "$photons" --seeds "$seeds" \
  --samplers random,sobol --direct photons --dir build/bench/sampler > build/bench/sampler.csv
/usr/bin/python3 - build/bench/sampler.csv <<'PY'
import csv, math, sys
from collections import defaultdict
err = defaultdict(list)
for r in csv.DictReader(open(sys.argv[1])):
    err[(r["scene"], int(r["photons"]), r["sampler"])].append(float(r["rel_rms"]))
print("| scene | photons | random | sobol | sobol / random |")
print("|---|---|---|---|---|")
for (scene, n) in sorted({(k[0], k[1]) for k in err}):
    rnd = err[(scene, n, "random")]; sob = err[(scene, n, "sobol")]
    # the RMS over seeds of each seed's relative RMS error
    a = math.sqrt(sum(x * x for x in rnd) / len(rnd)); b = math.sqrt(sum(x * x for x in sob) / len(sob))
    print(f"| {scene} | {n} | {100*a:.2f}% | {100*b:.2f}% | {b/a:.2f} |")
PY
