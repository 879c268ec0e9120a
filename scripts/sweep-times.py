#!/usr/bin/env python3
"""Where a reproduction's time went, per sweep, from what the sweeps wrote:

    python3 scripts/sweep-times.py runs/all

prints a markdown table, one row per sweep directory under the given one:
its runs, its wall time (sweep-done.json), the seconds its in-process
sessions took summed over runs (each is one thread: its CPU time), how many
of those were inside the brains (each run's log), its zenoh twins' seconds
(which run beside the sessions) and its ticks. Only the sweeps' own
records are read; nothing is re-run.
"""
import glob
import json
import os
import re
import sys

SESSION = re.compile(r"session completed: (\d+) ticks in ([\d.]+) s \([\d.]+ µs/tick; in the brains ([\d.]+) µs/tick")


def sweep_row(d):
    done = json.load(open(os.path.join(d, "sweep-done.json")))
    secs = brains = 0.0
    ticks = 0
    for log in glob.glob(os.path.join(d, "logs", "*.log")):
        if log.endswith(".zenoh.log"):
            continue
        m = SESSION.search(open(log, encoding="utf-8", errors="replace").read())
        if m:
            n = int(m.group(1))
            ticks += n
            secs += float(m.group(2))
            brains += n * float(m.group(3)) / 1e6
    twins = sum(c.get("seconds", 0.0) for c in done.get("checked", []))
    return [os.path.basename(d.rstrip("/")), done["runs"], done["seconds"], secs, brains, twins, ticks]


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    rows = [sweep_row(d) for d in sorted(glob.glob(os.path.join(sys.argv[1], "*", "")))
            if os.path.exists(os.path.join(d, "sweep-done.json"))]
    if not rows:
        sys.exit(f"no sweep directory (with a sweep-done.json) under {sys.argv[1]}")
    print("| sweep | runs | wall s | sessions s (summed) | of which brains s | twins s | ticks |")
    print("|---|---|---|---|---|---|---|")
    total = [0, 0.0, 0.0, 0.0, 0.0, 0]
    for r in rows:
        print(f"| {r[0]} | {r[1]} | {r[2]:.0f} | {r[3]:.0f} | {r[4]:.0f} | {r[5]:.0f} | {r[6] / 1e6:.1f} M |")
        total = [a + b for a, b in zip(total, r[1:])]
    print(f"| all | {total[0]} | {total[1]:.0f} | {total[2]:.0f} | {total[3]:.0f} | {total[4]:.0f} | {total[5] / 1e6:.1f} M |")


if __name__ == "__main__":
    main()
