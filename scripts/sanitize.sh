#!/usr/bin/env bash
# Runs the CPU-path tests under AddressSanitizer and UndefinedBehaviorSanitizer (a separate
# build in build-asan/). OpenCL tests are left out: PoCL's JIT is noisy under sanitizers.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DTPDE_SANITIZE=ON >/dev/null
cmake --build build-asan --target tpde-tests tpde-cl --parallel
cd build-asan
ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
  ./tests/tpde-tests --gtest_filter='-*Equivalence*:Devices.*:Scenes/*'
