#!/usr/bin/env bash
# Qualifies a host for the 40 Hz loop: how late does the machine wake a real-time thread?
#
#   scripts/host-latency.sh [SECONDS] [PRIORITY]      (defaults: 300 s, SCHED_FIFO 20)
#
# Runs cyclictest (Debian package rt-tests, installed here when missing) with one timer thread
# per CPU at the tracker and control threads' own SCHED_FIFO priority, waking every 1 ms, and
# judges the worst wake-up against the budgets of the tracker loop (docs/performance.md, "GUI"):
#   - a frame period is 25 ms. The default TX:0801 reply for three tools is 11 + 3 x 70 = 221
#     bytes, 19 ms on the wire at 115200 Bd (docs/devices.md), so about 6 ms are left: a wake-up
#     later than 5 ms can make the poller skip a frame number;
#   - the driver waits 50 ms past the reply's wire time (R6), and the stale-tracking watchdog
#     (R4) holds the motion after 100 ms without a fresh frame.
# Run it with nothing else on the machine, then again with the console open (GUI, --demo): what
# it reports is the machine, not CathNav, since cyclictest shares no code or lock with it.
# Exit status: 0 when no wake-up was later than 5 ms, 1 when one was, 2 on a usage error.
set -euo pipefail
SECONDS_TO_RUN="${1:-300}"
PRIORITY="${2:-20}"
case "$SECONDS_TO_RUN$PRIORITY" in
  *[!0-9]*) echo "usage: $0 [SECONDS] [PRIORITY] (whole numbers)" >&2; exit 2 ;;
esac
if [ "$SECONDS_TO_RUN" -lt 1 ] || [ "$PRIORITY" -lt 1 ] || [ "$PRIORITY" -gt 99 ]; then
  echo "usage: $0 [SECONDS >= 1] [PRIORITY 1..99]" >&2
  exit 2
fi

if ! command -v cyclictest >/dev/null 2>&1; then
  echo "host-latency: installing rt-tests (cyclictest)"
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends rt-tests >/dev/null
fi

out="$(mktemp)"
trap 'rm -f "$out"' EXIT
echo "host-latency: $(nproc) CPUs, kernel $(uname -r), ${SECONDS_TO_RUN} s at SCHED_FIFO ${PRIORITY}, 1-ms timer per CPU"
# -m: lock memory; -S: one thread per CPU, same interval (-d 0); --spike: list every wake-up
# later than 1 ms with its CLOCK_MONOTONIC stamp (in µs), to line up with a session's faults.csv.
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
$SUDO cyclictest -m -S -d 0 -p "$PRIORITY" -i 1000 -D "$SECONDS_TO_RUN" -q --spike=1000 >"$out" 2>&1 || {
  cat "$out" >&2
  echo "host-latency: cyclictest failed (real-time scheduling refused? run as root)" >&2
  exit 2
}

awk -v secs="$SECONDS_TO_RUN" '
  /^T:/ && /Max:/ {
    for (i = 1; i <= NF; i++) { if ($i == "C:") c = $(i + 1); if ($i == "Max:") m = $(i + 1) }
    printf "  CPU %s: %s wake-ups, worst %.2f ms\n", $2, c, m / 1000.0
    if (m > worst) worst = m
  }
  /Spike:/ {
    v = $4; sub(":", "", v); v += 0
    if (v > 1000) over1++
    if (v > 5000) over5++
    if (v > 25000) over25++
    if (v > 50000) { over50++; stamps = stamps sprintf(" %.3f", ($6 + 0) / 1e6) }
  }
  END {
    printf "  later than 1 ms: %d, 5 ms: %d, 25 ms: %d, 50 ms: %d (in %d s)\n", over1, over5, over25, over50, secs
    if (over50 > 0) printf "  later than 50 ms at CLOCK_MONOTONIC s:%s\n", stamps
    if (worst <= 5000) { print "host-latency: PASS: every wake-up within 5 ms, inside the 40 Hz frame'"'"'s slack"; exit 0 }
    if (worst <= 50000) print "host-latency: FAIL: wake-ups later than 5 ms; tracker frame numbers can be skipped"
    else print "host-latency: FAIL: wake-ups later than 50 ms; tracker replies can time out and the watchdog (R4) hold the motion"
    exit 1
  }' "$out"
