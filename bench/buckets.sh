#!/usr/bin/env bash
# Bucket parameters against time (issue #5): tpde-bench-buckets over patches per cube-face edge x
# depth slabs (and tile sizes, grid cell widths and cell aspects at the chosen pair) on the Cornell box at 6.3 mm (51,199 vertices,
# 1 M photons, default radius) and on the throughput room (46,100 vertices, 1.5 M photons = one of
# bench/throughput.sh's passes, r = 0.2). CSVs in build/bench/buckets-*.csv; prints, per scene,
# the fastest grid point next to the chosen one. Usage: bench/buckets.sh
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh -DTPDE_BUILD_BENCH=ON >/dev/null
mkdir -p build/bench
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)"
./build/tpde-scene cornell-box build/bench/cornell-50k.obj --cell 6.3
./build/tpde-scene big-room build/bench/big-room.obj
grid=(--patches 0,3,4,5,6,8,12,16 --slabs 0,1,2,3,5,8)
./build/tpde-bench-buckets build/bench/cornell-50k.obj --photons 1000000 "${grid[@]}" > build/bench/buckets-cornell.csv
./build/tpde-bench-buckets build/bench/cornell-50k.obj --photons 1000000 --patches 0 --slabs 0 --tile-sizes 16,32,64,128,256 > build/bench/buckets-cornell-tiles.csv
./build/tpde-bench-buckets build/bench/big-room.obj --photons 1500000 --radius 0.2 "${grid[@]}" > build/bench/buckets-room.csv
./build/tpde-bench-buckets build/bench/big-room.obj --photons 1500000 --radius 0.2 --patches 0 --slabs 0 --tile-sizes 16,32,64,128,256 > build/bench/buckets-room-tiles.csv
for s in cornell room; do  # grid cell width against the footprint radius, and height against width, at the chosen setting
  if [ $s = cornell ]; then a=(build/bench/cornell-50k.obj --photons 1000000); else a=(build/bench/big-room.obj --photons 1500000 --radius 0.2); fi
  ./build/tpde-bench-buckets "${a[@]}" --patches 0 --slabs 0 --cell-scales 0.25,0.35,0.5,0.75,1 > build/bench/buckets-$s-cells.csv
  ./build/tpde-bench-buckets "${a[@]}" --patches 0 --slabs 0 --cell-aspects 0,1,2,3,4,6 > build/bench/buckets-$s-aspects.csv
done
/usr/bin/python3 - <<'PY'
import csv
for name in ["cornell", "room"]:
    for kind in ["", "-tiles", "-cells", "-aspects"]:
        f = f"build/bench/buckets-{name}{kind}.csv"
        lines = open(f).read().splitlines()
        print(lines[0])
        rows = list(csv.DictReader(l for l in lines if not l.startswith("#")))
        best = min(rows, key=lambda r: float(r["total_s"]))
        chosen = [r for r in rows if r["auto"] == "1"]
        print("| | patches | slabs | tile | cell scale | cell aspect | entries | buckets s | pair s | estimate s | total s | efficiency |")
        print("|---|---|---|---|---|---|---|---|---|---|---|---|")
        for label, r in [("fastest", best)] + [("chosen", c) for c in chosen]:
            print(f"| {label} | {r['patches']} | {r['slabs']} | {r['tile']} | {r['cell_scale']} | {r['cell_aspect']} | "
                  f"{r['entries']} | {r['buckets_s']} | {r['pair_s']} | {r['estimate_s']} | {r['total_s']} | {r['efficiency']} |")
PY
