#!/usr/bin/env bash
# The Plücker pre-test against the exact test alone (tpde-cl --pretest plucker|exact), on the same
# rays and buckets per scene (tpde-bench-estimate, best of 3 after a warm-up), on the CPU path and
# PoCL: the bundled Cornell box gridded at 6.3 mm (1 M photons), one pass of the throughput room
# (1.5 M photons, r = 0.2) and the furnished room (1 M photons). Both give the same crossings
# (tests/test_equivalence.cpp); this prints their estimate seconds and the candidates and hits.
# Usage: bench/pretest.sh
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh -DTPDE_BUILD_BENCH=ON >/dev/null
export POCL_CACHE_DIR="${POCL_CACHE_DIR:-$PWD/build/pocl-cache}"
mkdir -p "$POCL_CACHE_DIR" build/bench
./build/tpde-scene cornell-box build/bench/cornell-50k.obj --cell 6.3 >/dev/null
./build/tpde-scene big-room build/bench/big-room.obj >/dev/null
./build/tpde-scene furnished-room build/bench/furnished-room.obj >/dev/null
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)"
out=build/bench/pretest.txt
: >"$out"
for scene in "cornell-50k --photons 1000000" "big-room --photons 1500000 --radius 0.2" "furnished-room --photons 1000000"; do
  read -r -a a <<<"$scene"
  for pretest in exact plucker; do
    ./build/tpde-bench-estimate "build/bench/${a[0]}.obj" "${a[@]:1}" --repeat 3 --pretest "$pretest" |
      awk -v s="${a[0]}" -v p="$pretest" '!/^#/ && $1 != "device" {print s, p, $0}' >>"$out"
  done
done
/usr/bin/python3 - "$out" <<'PY'
import sys
rows = {}
for line in open(sys.argv[1]):
    f = line.split()
    scene, pretest, device = f[0], f[1], f[2]
    est, cand, hits = float(f[-6]), int(f[-2]), int(f[-1])
    rows.setdefault((scene, "PoCL" if "Portable" in line else "CPU path"), {})[pretest] = (est, cand, hits)
print("| scene | device | exact s | plucker s | plucker / exact | candidates | hits |")
print("|---|---|---|---|---|---|---|")
for (scene, device), r in rows.items():
    e, p = r["exact"], r["plucker"]
    same = "" if e[1:] == p[1:] else " (differ!)"
    print(f"| {scene} | {device} | {e[0]:.3f} | {p[0]:.3f} | {p[0] / e[0]:.2f} | {e[1]:.3g} | {e[2]:.3g}{same} |")
PY
