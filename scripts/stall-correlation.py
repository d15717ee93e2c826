#!/usr/bin/env python3
"""Lines up a session's tracker losses with the host's scheduling stalls.

    cyclictest -m -S -d 0 -p 80 -i 1000 -D SECONDS -q --spike=5000 > cyclictest.txt &
    build/bin/cathnav ... --run-for SECONDS                     # records a session
    build/bin/cathnav-cli export SESSION --out EXPORT_DIR
    scripts/stall-correlation.py EXPORT_DIR cyclictest.txt [WINDOW_S]

A loss is a row of gaps.csv (frame numbers never fetched) or a tracker.reply_timeout /
tracker.stale row of faults.csv. It counts as explained by the host when a cyclictest spike (a
wake-up of a SCHED_FIFO 80 thread later than the trigger) ended within WINDOW_S (default
0.06 s) before the loss was logged, or up to 10 ms after. cyclictest stamps its spikes with
CLOCK_MONOTONIC in microseconds, the clock the session's t_s column uses, so no offset is needed.
docs/performance.md ("Where the lost frames go") shows a run.
"""
import csv
import re
import sys


def main(argv):
    if len(argv) not in (3, 4):
        print(__doc__.strip().splitlines()[0], file=sys.stderr)
        print("usage: stall-correlation.py EXPORT_DIR CYCLICTEST_OUTPUT [WINDOW_S]", file=sys.stderr)
        return 2
    export_dir, cyclictest_out = argv[1], argv[2]
    window = float(argv[3]) if len(argv) == 4 else 0.06
    if not window > 0:
        print("stall-correlation: WINDOW_S must be > 0", file=sys.stderr)
        return 2

    spikes = []  # (start_s, end_s, length_s, cpu)
    with open(cyclictest_out) as f:
        for line in f:
            m = re.match(r"T:\s*(\d+) Spike:\s*(\d+): TS:\s*(\d+)", line)
            if m:
                cpu, length, end = int(m.group(1)), int(m.group(2)) / 1e6, int(m.group(3)) / 1e6
                spikes.append((end - length, end, length, cpu))
    if not spikes:
        print("stall-correlation: no spikes in " + cyclictest_out + " (was --spike given?)", file=sys.stderr)

    losses = []
    with open(export_dir + "/gaps.csv") as f:
        for row in csv.DictReader(f):
            losses.append((float(row["t_s"]), "gap " + row["cause"] + " x" + row["count"]))
    with open(export_dir + "/faults.csv") as f:
        for row in csv.DictReader(f):
            if row["code"] in ("tracker.reply_timeout", "tracker.stale"):
                losses.append((float(row["t_s"]), row["code"]))
    losses.sort()

    explained = 0
    for t, what in losses:
        near = [s for s in spikes if s[1] >= t - window and s[0] <= t + 0.01]
        if near:
            explained += 1
            worst = max(near, key=lambda s: s[2])
            print(f"{t:.3f}  {what:30s}  stall {worst[2] * 1e3:6.1f} ms on CPU {worst[3]}, ended {worst[1]:.3f}")
        else:
            print(f"{t:.3f}  {what:30s}  no stall")
    longest = max((s[2] for s in spikes), default=0.0)
    print(f"losses {len(losses)}, explained by a stall {explained}; spikes {len(spikes)}, "
          f"over 25 ms {sum(1 for s in spikes if s[2] > 0.025)}, over 50 ms {sum(1 for s in spikes if s[2] > 0.05)}, "
          f"worst {longest * 1e3:.1f} ms")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
