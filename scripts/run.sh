#!/usr/bin/env bash
# Quick start, part one: installs dependencies, builds, and solves the bundled Cornell box,
# writing cornell-box.ply, cornell-box.png and cornell-box.json (statistics) in the repository root.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
export POCL_CACHE_DIR="${POCL_CACHE_DIR:-$PWD/build/pocl-cache}"
./build/tpde-cl scenes/cornell-box.obj -o cornell-box.ply --stats cornell-box.json --image cornell-box.png "$@"
