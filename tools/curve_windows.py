#!/usr/bin/env python3
"""Mean test return of each run directory's complete trials over windows of updates.

Usage: tools/curve_windows.py [--every V ...] WINDOW [WINDOW ...] -- RUN_DIR [RUN_DIR ...]

A WINDOW is FIRST-LAST (1-based updates, inclusive; cut to a trial's last update) or lastK (each
trial's own last K updates: trials that end at different updates are compared at their ends).
For each window and run directory: every complete trial's mean of `test_return_mean` over it, the
mean and standard deviation of those over trials, and the mean ESS of the weights per window.
With two run directories, also the difference of the first minus the second with its 95%
half-width (Welch). `--every V` (repeatable) adds the share of the window's updates at which
every test episode returned V (the test mean V with a zero interval): RockSample's learners, for
instance, test at exactly -100 (one illegal move) or +10 (straight to the exit) at most updates.
Used by docs/results/fig2_right.md and table1.md.
"""
import collections
import csv
import json
import statistics
import sys
from pathlib import Path


def trials(run_dir):
    """The complete trials' curves.csv rows by update (curves.csv also holds unfinished trials)."""
    summary = json.loads((Path(run_dir) / "summary.json").read_text())
    complete = {t["trial"] for t in summary["per_trial"]}
    by = collections.defaultdict(dict)
    with open(Path(run_dir) / "curves.csv") as f:
        for row in csv.DictReader(f):
            if int(row["trial"]) in complete:
                by[int(row["trial"])][int(row["update"])] = row
    return by


# Student's t 0.975 quantiles; a df between two entries takes the lower one (a wider interval).
T975 = [(1, 12.706), (2, 4.303), (3, 3.182), (4, 2.776), (5, 2.571), (6, 2.447), (7, 2.365),
        (8, 2.306), (9, 2.262), (10, 2.228), (12, 2.179), (14, 2.145), (16, 2.120), (18, 2.101),
        (20, 2.086), (25, 2.060), (30, 2.042), (60, 2.000), (120, 1.980)]


def t975(df):
    return [q for d, q in T975 if d <= max(df, 1)][-1]


def in_window(window, update, last_update):
    if window.startswith("last"):
        return update > last_update - int(window[4:])
    first, last = (int(x) for x in window.split("-"))
    return first <= update <= last


def main(argv):
    if "--" not in argv:
        sys.exit(__doc__)
    split = argv.index("--")
    everies, windows, head = [], [], iter(argv[:split])
    for a in head:
        if a == "--every":
            value = next(head, None)
            if value is None:
                sys.exit("curve_windows.py: --every needs a value (a test return, e.g. -100)")
            everies.append(float(value))
        else:
            windows.append(a)
    dirs = argv[split + 1:]
    per_dir = {d: trials(d) for d in dirs}
    for w in windows:
        means = {}
        for d, ts in per_dir.items():
            picked = [[r for u, r in sorted(rows.items()) if in_window(w, u, max(rows))] for rows in ts.values()]
            m = [statistics.mean(float(r["test_return_mean"]) for r in rows) for rows in picked]
            ess = [float(r["ess"]) for rows in picked for r in rows if r["ess"]]
            means[d] = m
            print(f"updates {w}  {d}: {len(m)} trials, mean {statistics.mean(m):.1f}, "
                  f"sd {statistics.stdev(m):.1f}, ess {statistics.mean(ess):.2f}")
            flat = [r for rows in picked for r in rows]
            for v in everies:
                share = sum(float(r["test_return_mean"]) == v and float(r["test_return_ci95"]) == 0
                            for r in flat) / len(flat)
                print(f"updates {w}  {d}: every test episode {v:g} at {share:.2f} of {len(flat)} updates")
        if len(dirs) == 2:
            a, b = means[dirs[0]], means[dirs[1]]
            va, vb = statistics.variance(a) / len(a), statistics.variance(b) / len(b)
            df = (va + vb) ** 2 / (va ** 2 / (len(a) - 1) + vb ** 2 / (len(b) - 1))
            half = t975(df) * (va + vb) ** 0.5
            print(f"updates {w}  difference {statistics.mean(a) - statistics.mean(b):.1f} "
                  f"± {half:.1f} (95%, Welch, df {df:.1f})")


if __name__ == "__main__":
    main(sys.argv[1:])
