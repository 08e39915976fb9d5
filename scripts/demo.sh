#!/usr/bin/env bash
# The main job: installs what is missing, builds, and runs the whole study on the built-in
# house. Prints the path of the report last. Extra arguments go to `latentmap demo`.
set -euo pipefail
cd "$(dirname "$0")/.."
LATENTMAP_TARGET=latentmap bash scripts/build.sh
exec ./build/latentmap demo --out out/demo "$@"
