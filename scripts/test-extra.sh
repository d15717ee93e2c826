#!/usr/bin/env bash
# The threaded suites (sim emulators on pseudo-terminals, devices, app, the OpenIGTLink server)
# under ThreadSanitizer,
# then a bounded libFuzzer run of the reply parsers and the OpenIGTLink handler when clang is available.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs="${CATHNAV_JOBS:-$(nproc)}"

echo "== ThreadSanitizer tree (threaded suites; at $(date +%T))"
cmake --preset tsan >/dev/null
targets=()
# Read the target list once: `grep -q` on a pipe would close it early, and under pipefail the
# writer's SIGPIPE would make a present target look absent.
available="$(cmake --build --preset tsan --target help)"
for t in test_sim test_devices test_app test_session test_igtl; do
  if grep -qx "\.\.\. $t" <<<"$available"; then targets+=("$t"); fi
done
echo "threaded suites under TSan: ${targets[*]}"
if [ ${#targets[@]} -ne 5 ]; then
  echo "expected five threaded suites in the TSan tree, found ${#targets[@]}" >&2
  exit 1
fi
if [ ${#targets[@]} -gt 0 ]; then
  cmake --build --preset tsan -j "$jobs" --target "${targets[@]}"
  # Each suite runs as shards (CATHNAV_TEST_SHARDS in the preset), two at a time.
  pattern="^($(IFS='|'; echo "${targets[*]}"))/shard"
  shards="$(ctest --preset tsan -N -R "$pattern" | grep -c '/shard' || true)"
  if [ "$shards" -lt ${#targets[@]} ]; then
    echo "the TSan tree registers $shards test shards for ${#targets[@]} suites" >&2
    exit 1
  fi
  TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1" ctest --preset tsan -j "$jobs" --no-tests=error -R "$pattern"
fi

if command -v clang++ >/dev/null && [ -x scripts/fuzz.sh ]; then
  echo "== bounded fuzz run (at $(date +%T))"
  bash scripts/fuzz.sh
fi
