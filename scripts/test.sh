#!/usr/bin/env bash
# The test suite: installs what is missing, builds, runs every unit and CLI test with ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
bash scripts/check-test-names.sh
cd build
OMP_NUM_THREADS=2 ctest --output-on-failure -j1
