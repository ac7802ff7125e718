"""Prints the table of the goal-use diagnostic (sessions 44-45) from entrance_trials.py's files: python
docs/results/nav_dev_h2/trials_table.py DIR RUN ... (for each run and goal range, DIR/RUN_RANGE.json with its own
goal views and DIR/RUN_RANGE_wrong.json with wrong ones: SPL and success over the trials, and own minus wrong per
goal, its mean and standard error over the goals: what the goal view is worth; DIR/random_RANGE.json, when there,
gives Random's row). A RUN of the form A+B (each relative to DIR, e.g. s44/g10c+s45/g10c_s1) pools seeds: its SPL
and success are the seeds' means, and own minus wrong is taken per goal over the seeds' mean, its error over the
goals. --ranges=1-3,4-10 names the goal ranges of the files (default 1-10,11-30)."""

import json
import os
import sys

import numpy as np

from selfnav.evaluation.metrics import standard_error


def pair(folder: str, run: str, rng: str):
    """(own, wrong) result dicts of one run and goal range, or None when either file is missing."""
    own_path, wrong_path = (os.path.join(folder, f"{run}_{rng}{s}.json") for s in ("", "_wrong"))
    if not (os.path.exists(own_path) and os.path.exists(wrong_path)):
        return None
    own, wrong = json.load(open(own_path)), json.load(open(wrong_path))
    assert not own.get("wrong_goals") and wrong["wrong_goals"], (own_path, wrong_path)
    assert own["per_goal"].keys() == wrong["per_goal"].keys(), (own_path, wrong_path)
    return own, wrong


def row(folder: str, spec: str, rng: str) -> str:
    pairs = [pair(folder, run, rng) for run in spec.split("+")]
    if any(p is None for p in pairs):
        return f"| {spec} | {rng} | missing | | | |"
    goals = pairs[0][0]["per_goal"].keys()
    assert all(own["per_goal"].keys() == goals for own, _ in pairs), f"{spec}: the seeds were judged on other goals"
    diff = 100 * np.mean([[own["per_goal"][k]["spl"] - wrong["per_goal"][k]["spl"] for k in goals]
                          for own, wrong in pairs], axis=0)
    mean = lambda side, key: 100 * np.mean([p[side][key] for p in pairs])  # noqa: E731
    if len(pairs) == 1:
        own, wrong = pairs[0]
        own_spl = f"{100 * own['spl']:.1f} ± {100 * own['spl_se']:.1f}"
        wrong_spl = f"{100 * wrong['spl']:.1f} ± {100 * wrong['spl_se']:.1f}"
    else:
        own_spl, wrong_spl = f"{mean(0, 'spl'):.1f}", f"{mean(1, 'spl'):.1f}"
    return (f"| {spec} | {rng} | {own_spl} | {wrong_spl} | {diff.mean():+.1f} ± {standard_error(diff):.1f} | "
            f"{mean(0, 'success'):.0f} / {mean(1, 'success'):.0f} |")


args = [a for a in sys.argv[1:] if not a.startswith("--ranges=")]
ranges = next((a.split("=", 1)[1] for a in sys.argv[1:] if a.startswith("--ranges=")), "1-10,11-30").split(",")
folder, runs = args[0], args[1:]
print("| run | goals | SPL %, own goal views | with wrong views | own - wrong, per goal | success %, own / wrong |")
print("|---|---|---|---|---|---|")
for rng in ranges:
    rnd = os.path.join(folder, f"random_{rng}.json")
    if os.path.exists(rnd):
        r = json.load(open(rnd))
        print(f"| Random | {rng} | {100 * r['spl']:.1f} ± {100 * r['spl_se']:.1f} | | | {100 * r['success']:.0f} |")
    for spec in runs:
        print(row(folder, spec, rng))
