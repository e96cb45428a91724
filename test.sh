#!/usr/bin/env bash
# IR Trainer: install what is missing, build, run ctest (benchmarks are not gated: `bench` target).
set -euo pipefail
cd "$(dirname "$0")"
source scripts/setup.sh
irsim_setup
cd build
ctest --output-on-failure -j2 --timeout 900 "$@"
