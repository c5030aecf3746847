#!/usr/bin/env bash
# Crease bias (issue #16): tpde's plain and local-linear estimates at the clipped vertices of a real
# scene against an independent path tracer, with each one's seed-to-seed noise. Defaults: McGuire's
# CornellBox-Original, 4 M photons, r = 0.04, --max-edge 0.06, 4,096 reference paths per vertex
# (about a minute on the project's 2-core VM). Usage: bench/crease.sh [--photons N] [--radius R] ...
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh -DTPDE_BUILD_BENCH=ON >/dev/null
./build/tpde-bench-crease --scene ../shared/scenes/cornell-box-original/CornellBox-Original.obj \
  --photons 4000000 --radius 0.04 --max-edge 0.06 --paths 4096 "$@"
