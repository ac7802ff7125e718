"""Would pairing goals sharpen the report's comparisons? For pairs of navigators on one house's archive (3 seeds,
the same 100 goals), the standard error of the mean SPL difference, unpaired (as the report: each side's error
with the seed spread, added in quadrature) and paired (the per-goal difference, averaged over seeds, plus the
seed spread of the difference), and the correlation of the two methods' per-goal SPL. Reads the archive only.

    python docs/results/repro_cpu3_h910/paired.py docs/results/repro_cpu3_h910/house_9
"""
import json
import os
import sys

import numpy as np

from selfnav.evaluation.metrics import goal_columns, seeded_standard_error, spl_terms
from selfnav.runtime.reproduce import seed_folder

PAIRS = [("ours_dense", "ours_sparse"), ("ours_sparse", "supervised_nav"), ("supervised_nav", "sptm"),
         ("sptm", "random"), ("ours_sparse", "random"), ("ours_dense", "random"), ("supervised_nav", "random")]


def per_goal(base: str, method: str) -> np.ndarray:
    """seeds x goals: each goal's SPL term, goals in their eval-set order."""
    out = []
    for seed in range(3):
        path = os.path.join(seed_folder(base, seed), method, "eval.json")
        if os.path.exists(path):
            goals = sorted(json.load(open(path))["goals"], key=lambda r: r["goal"])
            out.append(spl_terms(*goal_columns(goals)))
    return np.array(out)


def main(base: str) -> None:
    print("| A - B | difference (SPL points) | unpaired SE | paired SE | per-goal correlation |")
    print("|---|---|---|---|---|")
    for a, b in PAIRS:
        A, B = per_goal(base, a), per_goal(base, b)
        d = A - B
        paired = seeded_standard_error(list(d))  # the report's error, of the per-goal differences
        unpaired = np.hypot(seeded_standard_error(list(A)), seeded_standard_error(list(B)))
        r = np.corrcoef(A.mean(0), B.mean(0))[0, 1]
        print(f"| {a} - {b} | {100 * d.mean():+.1f} | {100 * unpaired:.1f} | {100 * paired:.1f} | {r:.2f} |")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "docs/results/repro_cpu3_h910/house_9")
