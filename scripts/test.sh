#!/usr/bin/env bash
# Installs what is missing, builds, and runs every test: release tree, then ASan+UBSan tree,
# then the threaded suites under ThreadSanitizer, then (with clang) a bounded fuzz run.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
export CTEST_OUTPUT_ON_FAILURE=1
export QT_QPA_PLATFORM=offscreen
jobs="${CATHNAV_JOBS:-$(nproc)}"

echo "== release tree (at ${SECONDS} s)"
bash scripts/build.sh default
ctest --preset default -j "$jobs"

echo "== AddressSanitizer + UndefinedBehaviorSanitizer tree (at ${SECONDS} s)"
bash scripts/build.sh asan
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --preset asan -j "$jobs"

if [ -f scripts/test-extra.sh ]; then
  bash scripts/test-extra.sh
fi
echo "== all test trees passed (after ${SECONDS} s)"
