#!/usr/bin/env bash
# The unit and CLI tests again under AddressSanitizer + UndefinedBehaviorSanitizer, built
# into build-asan/ (-O1, so the training tests stay within CI's time). Any report fails the
# run: UBSan does not recover, ASan aborts on the first error.
# Leak reports from the system's OSMesa/LLVM and fontconfig, which keep process-lifetime
# caches, are suppressed in tests/sanitizers/lsan.supp; leaks in latentmap code are not.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" \
  -DLATENTMAP_SANITIZE=ON >/dev/null
cmake --build build-asan -j"$(nproc)"
cd build-asan
export ASAN_OPTIONS="abort_on_error=1:detect_stack_use_after_return=0:strict_string_checks=1"
export LSAN_OPTIONS="suppressions=$PWD/../tests/sanitizers/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
OMP_NUM_THREADS=2 ctest --output-on-failure -j1 --timeout 1200
