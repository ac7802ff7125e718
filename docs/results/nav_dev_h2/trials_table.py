"""Prints the table of session 44's goal-use diagnostic from entrance_trials.py's files: python
docs/results/nav_dev_h2/trials_table.py DIR RUN ... (for each run and goal range, DIR/RUN_RANGE.json with its own
goal views and DIR/RUN_RANGE_wrong.json with wrong ones: SPL and success over the trials, and own minus wrong per
goal, its mean and standard error over the goals: what the goal view is worth; DIR/random_RANGE.json, when there,
gives Random's row)."""

import json
import os
import sys

import numpy as np

from selfnav.evaluation.metrics import standard_error

folder, runs = sys.argv[1], sys.argv[2:]
print("| run | goals | SPL %, own goal views | with wrong views | own - wrong, per goal | success %, own / wrong |")
print("|---|---|---|---|---|---|")
for rng in ("1-10", "11-30"):
    rnd = os.path.join(folder, f"random_{rng}.json")
    if os.path.exists(rnd):
        r = json.load(open(rnd))
        print(f"| Random | {rng} | {100 * r['spl']:.1f} ± {100 * r['spl_se']:.1f} | | | {100 * r['success']:.0f} |")
    for run in runs:
        own_path, wrong_path = (os.path.join(folder, f"{run}_{rng}{s}.json") for s in ("", "_wrong"))
        if not (os.path.exists(own_path) and os.path.exists(wrong_path)):
            print(f"| {run} | {rng} | missing | | | |")
            continue
        own, wrong = json.load(open(own_path)), json.load(open(wrong_path))
        assert not own.get("wrong_goals") and wrong["wrong_goals"], (own_path, wrong_path)
        diff = 100 * np.array([own["per_goal"][k]["spl"] - wrong["per_goal"][k]["spl"] for k in own["per_goal"]])
        print(f"| {run} | {rng} | {100 * own['spl']:.1f} ± {100 * own['spl_se']:.1f} | {100 * wrong['spl']:.1f} ± "
              f"{100 * wrong['spl_se']:.1f} | {diff.mean():+.1f} ± {standard_error(diff):.1f} | "
              f"{100 * own['success']:.0f} / {100 * wrong['success']:.0f} |")
