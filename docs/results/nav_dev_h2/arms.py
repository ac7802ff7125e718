"""Prints each arm's SPL over its run seeds against the control's, as this folder's README reports them from session
24 on: python docs/results/nav_dev_h2/arms.py CONTROL ARM ... where each name is an arm of runs/h2_<name>{,_s1,_s2}
(e.g. dense g95). Per arm: the seeds' SPL % on the eval set, their mean ± the standard error over the seeds' means
(the goal sampling is shared by every arm, so it is left out), and the difference from the control's mean with the
two errors combined in quadrature. Seeds not yet evaluated are skipped."""

import json
import os
import sys

import numpy as np

from selfnav.evaluation.metrics import goal_columns, spl_terms, standard_error


def spl(path: str) -> float:
    s, l, d = goal_columns(json.load(open(path))["goals"])
    return 100 * float(np.mean(spl_terms(s, l, d)))


def seeds(arm: str) -> list:
    paths = [f"runs/h2_{arm}{suffix}/eval.json" for suffix in ("", "_s1", "_s2")]
    return [spl(p) for p in paths if os.path.exists(p)]


def mean_se(v: list) -> tuple:
    se = standard_error(v)
    return float(np.mean(v)), float("nan") if se is None else se


if len(sys.argv) < 3:
    sys.exit(__doc__)
c_mean, c_se = mean_se(seeds(sys.argv[1]))
print("| arm | SPL % per seed | mean ± SE over seeds | minus the control |\n|---|---|---|---|")
for arm in sys.argv[1:]:
    v = seeds(arm)
    if not v:
        print(f"| {arm} | none evaluated | | |")
        continue
    m, se = mean_se(v)
    diff = "the control" if arm == sys.argv[1] else f"{m - c_mean:+.1f} ± {np.hypot(se, c_se):.1f}"
    print(f"| {arm} | {' / '.join(f'{x:.1f}' for x in v)} | {m:.1f} ± {se:.1f} | {diff} |")
