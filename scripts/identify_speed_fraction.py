#!/usr/bin/env python3
"""Identifies controller.cartesian_speed_fraction for a scenario (README, "3-D catching").

The fraction scales the planner's and the CLIK's EE speed caps (Franka's 1.7 m/s and 2.5 rad/s
reflex limits). Neither the paper nor Franka gives the share a 3-D catch can track: the caps are
Cartesian, while what binds is the joint box at the catch poses. So it is fitted by a stated loss
on a training set of seeds, and checked on seeds it did not see.

Loss of one fraction f on the training seeds (one `imacatch sweep` each):
    misses + 10 * safety locks + uncertain trials
where an uncertain trial is one whose largest safety signal is within 10 % of its threshold
(trials.csv safety_ratio_max >= 0.9; the project's no-knife-edge rule). To keep the choice off a
cliff, f is scored by the worst loss of f - step, f and f + step (the robust loss); the fraction
chosen has the least robust loss, and on a tie the middle of the tied run of grid values.

Usage:
  scripts/identify_speed_fraction.py [--scenario configs/throw-3d.yaml] [--seed 1] [--trials 100]
      [--grid 0.5:0.9:0.05] [--set perception.mode=direct] [--jobs 2] [--out out/identify-speed]
Prints the table (Markdown) and the chosen fraction. Exit 0 on success, 3 if a sweep failed.
"""
import argparse
import csv
import json
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)


def grid_of(text):
    lo, hi, step = (float(v) for v in text.split(":"))
    if not (0.0 < lo <= hi <= 1.0 and step > 0.0):
        raise ValueError("--grid: want lo:hi:step with 0 < lo <= hi <= 1 and step > 0, got " + text)
    n = int(round((hi - lo) / step))
    return [round(lo + k * step, 6) for k in range(n + 1)], step


def score(trials_csv):
    """(caught, misses, locks, uncertain, trials) of one sweep's trials.csv."""
    rows = list(csv.DictReader(open(trials_csv)))
    locks = sum(1 for r in rows if r["safety_lock"] == "1")
    caught = sum(1 for r in rows if r["success"] == "1")
    uncertain = sum(1 for r in rows if r["safety_ratio_max"] and float(r["safety_ratio_max"]) >= 0.9)
    return caught, len(rows) - caught - locks, locks, uncertain, len(rows)


def loss_of(s):
    _, misses, locks, uncertain, _ = s
    return misses + 10 * locks + uncertain


def choose(grid, losses):
    """Robust loss per grid value (worst of itself and its neighbours) and the chosen value."""
    robust = []
    for k in range(len(grid)):
        around = [losses[j] for j in (k - 1, k, k + 1) if 0 <= j < len(grid)]
        robust.append(max(around))
    best = min(robust)
    runs, run = [], []
    for k, r in enumerate(robust):
        if r == best:
            run.append(k)
        elif run:
            runs.append(run)
            run = []
    if run:
        runs.append(run)
    widest = max(runs, key=len)  # the widest tied run; its middle (the lower middle if even)
    return robust, grid[widest[(len(widest) - 1) // 2]]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scenario", default=os.path.join(ROOT, "configs", "throw-3d.yaml"))
    ap.add_argument("--method", default="VM-VIC")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--trials", type=int, default=100)
    ap.add_argument("--grid", default="0.5:0.9:0.05")
    ap.add_argument("--set", action="append", default=[], help="extra scenario override (repeatable)")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--out", default=os.path.join(ROOT, "out", "identify-speed"))
    ap.add_argument("--cli", default=os.path.join(ROOT, "build", "bin", "imacatch"))
    a = ap.parse_args()
    try:
        grid, _ = grid_of(a.grid)
    except ValueError as e:
        print(e, file=sys.stderr)
        return 1
    scores = []
    for f in grid:
        out = os.path.join(a.out, "f%.3f" % f)
        cmd = [a.cli, "sweep", a.scenario, "--method", a.method, "--trials", str(a.trials),
               "--seed", str(a.seed), "--jobs", str(a.jobs), "--out", out,
               "--set", "controller.cartesian_speed_fraction=%g" % f]
        for s in a.set:
            cmd += ["--set", s]
        r = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        # A sweep whose trials fail (not caught) still writes its table and exits 3.
        if not os.path.exists(os.path.join(out, "trials.csv")):
            print("sweep failed for f = %g (exit %d): %s" % (f, r.returncode, r.stderr.strip()), file=sys.stderr)
            return 3
        scores.append(score(os.path.join(out, "trials.csv")))
        s = json.load(open(os.path.join(out, "summary.json")))
        scores[-1] = scores[-1] + (s["metrics"]["VME_mps"]["median"], s["metrics"]["x_err_m"]["median"])
        print("f = %.3f: caught %d, misses %d, locks %d, uncertain %d of %d" % ((f,) + scores[-1][:5]),
              file=sys.stderr, flush=True)
    losses = [loss_of(s[:5]) for s in scores]
    robust, chosen = choose(grid, losses)
    print("| f | caught | misses | safety locks | uncertain (≥ 0.9) | loss | robust loss | VME median | x̃ median |")
    print("|---|---|---|---|---|---|---|---|---|")
    for f, s, l, r in zip(grid, scores, losses, robust):
        mark = "**" if f == chosen else ""
        print("| %s%.2f%s | %d / %d | %d | %d | %d | %d | %s%d%s | %.2f m/s | %.0f mm |" %
              (mark, f, mark, s[0], s[4], s[1], s[2], s[3], l, mark, r, mark, s[5], 1000 * s[6]))
    print("chosen: controller.cartesian_speed_fraction = %.2f" % chosen)
    return 0


if __name__ == "__main__":
    sys.exit(main())
