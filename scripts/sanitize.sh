#!/usr/bin/env bash
# Runs the tests under AddressSanitizer and UndefinedBehaviorSanitizer (a separate build in
# build-asan/): every CPU-path test, then the OpenCL path on PoCL for two equivalence tests (a small
# scene and chunked rays), which is where host arrays are handed to the device. The rest of the
# OpenCL tests are left out for time: PoCL's JIT compiles slowly under the sanitizers. The memory
# budget tests (Memory.*, SharedMaxEdge.*) are left out too: under ASan the resident memory is mostly
# its shadow and allocator (about 830 MB at startup), so they run in the plain build only, as do the
# oracle's PoCL cases (*_pocl_*: the same kernel source as its CPU cases). So do the real-scene
# checks (RealScenes.*: Sponza and Sibenik at defaults), for time: their code is the rest's.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DTPDE_SANITIZE=ON >/dev/null
cmake --build build-asan --target tpde-tests tpde-cl --parallel
export POCL_CACHE_DIR="${POCL_CACHE_DIR:-$PWD/build-asan/pocl-cache}"
mkdir -p "$POCL_CACHE_DIR"
cd build-asan
export ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1
./tests/tpde-tests --gtest_filter='-*Equivalence*:Devices.*:Memory.*:*SharedMaxEdge*:RealScenes.*:*_pocl_*'
TPDE_REQUIRE_OPENCL=1 ./tests/tpde-tests \
  --gtest_filter='Scenes/Equivalence.CpuAndPoclAgreeAndMatchTheOracle/soup_a:Equivalence.ChunkedRaysGiveTheSameCounts'
