#!/usr/bin/env bash
# Builds (installing what is missing) and runs every test.
#   scripts/test.sh               tests of the Release build in build/
#   scripts/test.sh --sanitize    the same tests under AddressSanitizer + UBSan in build-asan/
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=build
if [ "${1:-}" = "--sanitize" ]; then
  BUILD_DIR=build-asan
  export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1
  export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
fi
scripts/setup.sh --test-deps "$@"  # --test-deps: chromium for the browser view test
ctest --test-dir "$BUILD_DIR" --output-on-failure --no-tests=error -j2
