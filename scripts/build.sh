#!/usr/bin/env bash
# Configures and builds latentmap (Release) into build/. Usage: scripts/build.sh [cmake args…]
# LATENTMAP_TARGET=latentmap builds the application alone (the main job needs no tests).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
cmake --build build -j"$(nproc)" ${LATENTMAP_TARGET:+--target "$LATENTMAP_TARGET"}
