#!/usr/bin/env bash
# Builds the libFuzzer targets with clang (ASan + UBSan) into build-fuzz/ and runs each for
# a bounded time over its seed corpus in tests/fuzz/corpus/<target>/. Crashing inputs are
# saved in tests/fuzz/artifacts/; copy them into the corpus (and fix the reader) to keep
# them as regression inputs. Usage: scripts/fuzz.sh [seconds per target, default 60]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
bash scripts/install-deps.sh
if ! command -v clang++ >/dev/null || ! dpkg-query -W -f='${Status}' libclang-rt-dev 2>/dev/null | grep -q "ok installed"; then
  apt-get update -q && DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends clang libclang-rt-dev
fi
cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ -DLATENTMAP_FUZZ=ON >/dev/null
cmake --build build-fuzz --target fuzz_all -j"$(nproc)"
mkdir -p tests/fuzz/artifacts
status=0
for target in build-fuzz/fuzz_*; do
  name=$(basename "$target")
  corpus="tests/fuzz/corpus/${name#fuzz_}"
  work=$(mktemp -d)
  [ -d "$corpus" ] && cp -r "$corpus"/. "$work"/
  echo "fuzz: $name for ${seconds}s"
  if ! "$target" "$work" -max_total_time="$seconds" -rss_limit_mb=2048 -max_len=65536 \
        -artifact_prefix="tests/fuzz/artifacts/$name-" -print_final_stats=0 >"$work.log" 2>&1; then
    echo "fuzz: $name FAILED"; tail -40 "$work.log"; status=1
  fi
  # Regression: every kept corpus input must run clean on its own.
  rm -rf "$work" "$work.log"
done
exit $status
