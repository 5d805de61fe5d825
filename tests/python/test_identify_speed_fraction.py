"""scripts/identify_speed_fraction.py: its loss, its robust choice (checked against values worked
out by hand), and one end-to-end run of the CLI on two trials."""
import csv
import importlib.util
import os
import re
import subprocess
import sys

import pytest

from conftest import ROOT

SCRIPT = os.path.join(ROOT, "scripts", "identify_speed_fraction.py")


def load_script():
    spec = importlib.util.spec_from_file_location("identify_speed_fraction", SCRIPT)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_the_robust_choice_takes_the_worst_neighbour_and_the_middle_of_a_tie():
    m = load_script()
    grid = [0.5, 0.55, 0.6, 0.65, 0.7, 0.75]
    # By hand: robust = max over k-1, k, k+1 -> [9, 9, 3, 3, 8, 8] (0.7 sees 0.75's 8); the tied
    # run 0.6-0.65 (two values): its lower middle.
    robust, chosen = m.choose(grid, [9, 3, 3, 0, 3, 8])
    assert robust == [9, 9, 3, 3, 8, 8]
    assert chosen == 0.6
    robust, chosen = m.choose(grid, [9, 1, 0, 0, 1, 9])
    assert robust == [9, 9, 1, 1, 9, 9]
    assert chosen == 0.6
    # A single best value with bad neighbours loses to a flat one.
    robust, chosen = m.choose(grid, [0, 20, 0, 2, 2, 2])
    assert robust == [20, 20, 20, 2, 2, 2] and chosen == 0.7


def test_the_loss_counts_misses_locks_and_trials_near_a_limit(tmp_path):
    m = load_script()
    path = tmp_path / "trials.csv"
    rows = [  # success, safety_lock, safety_ratio_max
        ("1", "0", "0.85"), ("1", "0", "0.90"), ("0", "0", "0.40"), ("0", "1", "1.02"), ("1", "0", ""),
    ]
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["k", "seed", "success", "safety_lock", "safety_ratio_max"])
        for k, (s, l, r) in enumerate(rows):
            w.writerow([k, k + 1, s, l, r])
    s = m.score(str(path))
    assert s == (3, 1, 1, 2, 5)  # caught, misses (not caught, not locked), locks, >= 0.9, trials
    assert m.loss_of(s) == 1 + 10 * 1 + 2
    with pytest.raises(ValueError):
        m.grid_of("0.9:0.5:0.05")


def test_a_two_trial_identification_runs_end_to_end(tmp_path):
    cli = os.environ.get("IMACATCH_BIN", os.path.join(ROOT, "build", "bin", "imacatch"))
    if not os.path.exists(cli):
        pytest.skip("no CLI built")
    r = subprocess.run([sys.executable, SCRIPT, "--cli", cli, "--seed", "2001", "--trials", "2",
                        "--grid", "0.6:0.65:0.05", "--set", "perception.mode=direct", "--jobs", "2",
                        "--out", str(tmp_path)], capture_output=True, text=True, timeout=240)
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    assert re.fullmatch(r"chosen: controller\.cartesian_speed_fraction = 0\.6[05]", lines[-1])
    assert sum(1 for l in lines if l.startswith("| 0.6") or l.startswith("| **0.6")) == 2
    for f in ("0.600", "0.650"):
        assert len(list(csv.DictReader(open(tmp_path / ("f" + f) / "trials.csv")))) == 2
