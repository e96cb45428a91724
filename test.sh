#!/usr/bin/env bash
# IR Trainer: install what is missing, build, run ctest (benchmarks are not gated: `bench` target).
set -euo pipefail
cd "$(dirname "$0")"
source scripts/setup.sh
irsim_setup
cd build
# the long grids (label validation) only when asked for: ./test.sh -L validation
if [ $# -eq 0 ]; then set -- -LE validation; fi
ctest --output-on-failure -j2 --timeout 900 "$@"
