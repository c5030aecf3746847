#!/usr/bin/env bash
# The radius per vertex (issue #15): tpde-bench-sweep on the four exact scenes with the default
# per-vertex radius (host/solve/vertex_radius.h) against the scene-wide rule (--radius-rule
# sphere), Sobol photons, several seeds; prints per scene and photon count the relative RMS error
# and the bias against the exact answer, the median radius and the ratio per-vertex / scene-wide.
# CSV in build/bench/radius.csv. Usage: bench/radius.sh [PHOTONS (comma-separated)] [SEEDS]
set -euo pipefail
cd "$(dirname "$0")/.."
photons="${1:-100000,1000000}"
seeds="${2:-2}"
cmake --build build --target tpde-bench-sweep >/dev/null
mkdir -p build/bench
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)"
./build/tpde-bench-sweep --estimators cpu --radii auto,sphere --photons "$photons" --seeds "$seeds" \
  --samplers sobol --dir build/bench/radius > build/bench/radius.csv
/usr/bin/python3 - build/bench/radius.csv <<'PY'
import csv, math, sys
from collections import defaultdict
g = defaultdict(list)
for r in csv.DictReader(open(sys.argv[1])):
    g[(r["scene"], int(r["photons"]), r["rule"])].append(r)
rms = lambda rows: math.sqrt(sum(float(x["rel_rms"]) ** 2 for x in rows) / len(rows))
bias = lambda rows: sum(float(x["bias"]) for x in rows) / len(rows)
print("| scene | photons | scene-wide rule: error, bias | per vertex: error, bias | median r / R | per vertex / scene-wide |")
print("|---|---|---|---|---|---|")
for (scene, n) in sorted({(k[0], k[1]) for k in g}):
    a, b = g[(scene, n, "sphere")], g[(scene, n, "auto")]
    print(f"| {scene} | {n} | {100*rms(a):.2f}%, {100*bias(a):+.2f}% | {100*rms(b):.2f}%, {100*bias(b):+.2f}% | "
          f"{float(b[0]['radius_fraction']):.3f} | {rms(b)/rms(a):.2f} |")
PY
