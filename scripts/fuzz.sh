#!/usr/bin/env bash
# Builds the libFuzzer harness with clang (ASan + UBSan) and fuzzes, from fuzz/corpus, the scene
# loader, the MTL reader, tpde-cl's command line and a tiny pipeline run (fuzz/fuzz_scene.cpp: an
# input may carry an MTL part after a "%%MTL" line and arguments after a "%%ARGS" line): a fixed
# number of runs from a fixed seed, so that a CI run is reproducible (default 30,000 runs: 28 s
# on the 2-core VM). Crashes land in build-fuzz/ as crash-*; each one goes into fuzz/corpus as
# regression_*, which Loader.FuzzRegressionsLoadAndSolve replays. Then the result readers
# (fuzz/fuzz_result.cpp, from fuzz/corpus_result) and the glTF scene loader (fuzz/fuzz_gltf.cpp,
# from fuzz/corpus_gltf), 10,000 runs each by default.
# Usage: scripts/fuzz.sh [runs] [seed] [runs of each of the other two]
set -euo pipefail
cd "$(dirname "$0")/.."
runs="${1:-30000}"
seed="${2:-1}"
runs_each="${3:-10000}"
CXX=clang++ CC=clang cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DTPDE_FUZZ=ON \
  -DTPDE_BUILD_TESTS=OFF >/dev/null
cmake --build build-fuzz --target fuzz-scene fuzz-result fuzz-gltf --parallel
cd build-fuzz
rm -rf corpus && mkdir corpus && cp ../fuzz/corpus/* corpus/
ASAN_OPTIONS=detect_leaks=0 ./fuzz/fuzz-scene -runs="$runs" -seed="$seed" -max_len=4096 -timeout=20 \
  -rss_limit_mb=4096 -dict=../fuzz/obj.dict corpus
for target in result gltf; do
  rm -rf "corpus_$target" && mkdir "corpus_$target" && cp "../fuzz/corpus_$target"/* "corpus_$target"/
  ASAN_OPTIONS=detect_leaks=0 "./fuzz/fuzz-$target" -runs="$runs_each" -seed="$seed" -max_len=8192 -timeout=20 \
    -rss_limit_mb=4096 "corpus_$target"
done
