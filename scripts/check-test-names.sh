#!/usr/bin/env bash
# ctest runs each Catch2 test by its name: a name with ';' becomes two names that match no test
# (and pass), one starting with '-' is read as an option. Fails when a name would do either, or
# when ctest does not hold exactly the binary's tests.
set -euo pipefail
cd "$(dirname "$0")/../build"
names=$( (./latentmap_tests --list-test-names-only || true) | sed "/^$/d")
bad=$(printf '%s\n' "$names" | grep -E ';|^-' || true)
if [ -n "$bad" ]; then
  echo "check-test-names: these test names break ctest (no ';', no leading '-'):" >&2
  printf '%s\n' "$bad" | sed 's/^/  /' >&2
  exit 1
fi
binary=$(printf '%s\n' "$names" | wc -l)
registered=$(ctest -N | sed -n 's/^Total Tests: //p')
if [ "$binary" != "$registered" ]; then
  echo "check-test-names: the binary has $binary tests, ctest $registered" >&2
  exit 1
fi
