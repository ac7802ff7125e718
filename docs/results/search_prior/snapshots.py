"""SPL of each training snapshot of a run, shown its own goal views and wrong ones (the files `selfnav eval
--checkpoint` and `--wrong-goals` wrote into the run), with the per-goal difference (mean ± standard error over the
goals; each goal starts where the last ended, so the pairs are loose).

    python docs/results/search_prior/snapshots.py RUN     # or a folder of copies named *eval_curve_*.json
"""

from __future__ import annotations

import glob
import json
import os
import re
import sys

import numpy as np

from table import goal_spl  # this folder's table.py: one goal's SPL term


def main(run: str) -> int:
    print("| snapshot (updates) | SPL %, own views | wrong views | own - wrong, per goal | success %, own / wrong |")
    print("|---|---|---|---|---|")
    for own_path in sorted(glob.glob(os.path.join(run, "*eval_curve_*.json"))):
        if own_path.endswith("_wrong_goals.json"):
            continue
        wrong_path = own_path[:-len(".json")] + "_wrong_goals.json"
        own = json.load(open(own_path))
        wrong = json.load(open(wrong_path)) if os.path.exists(wrong_path) else None
        n = int(re.search(r"eval_curve_(\d+)\.json$", own_path).group(1))
        cells = [f"{100 * own['spl']:.1f}", "", "", f"{100 * own['success']:.0f}"]
        if wrong:
            d = [goal_spl(a) - goal_spl(b) for a, b in zip(own["goals"], wrong["goals"])]
            cells[1] = f"{100 * wrong['spl']:.1f}"
            cells[2] = f"{100 * np.mean(d):+.1f} ± {100 * np.std(d, ddof=1) / np.sqrt(len(d)):.1f}"
            cells[3] += f" / {100 * wrong['success']:.0f}"
        print(f"| {n} | " + " | ".join(cells) + " |")
    return 0


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    sys.exit(main(sys.argv[1]))
