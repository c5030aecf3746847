#!/usr/bin/env bash
# Builds the libFuzzer harness with clang (ASan + UBSan) and fuzzes the scene loader and a tiny
# pipeline run for a bounded time (default 60 s) from fuzz/corpus. Crashes land in build-fuzz/
# as crash-*; each one becomes a regression test in tests/test_loader.cpp.
# Usage: scripts/fuzz.sh [seconds]
set -euo pipefail
cd "$(dirname "$0")/.."
secs="${1:-60}"
CXX=clang++ CC=clang cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DTPDE_FUZZ=ON \
  -DTPDE_BUILD_TESTS=OFF >/dev/null
cmake --build build-fuzz --target fuzz-scene --parallel
mkdir -p build-fuzz/corpus
cp -n fuzz/corpus/* build-fuzz/corpus/ 2>/dev/null || true
cd build-fuzz
ASAN_OPTIONS=detect_leaks=0 ./fuzz/fuzz-scene -max_total_time="$secs" -max_len=4096 -timeout=20 -rss_limit_mb=4096 \
  -dict=../fuzz/obj.dict corpus
