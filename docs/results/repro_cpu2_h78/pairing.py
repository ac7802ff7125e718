"""Would pairing methods on the same goals shrink the error of their SPL differences? Per house and seed: the
correlation of each method's per-goal SPL with Random's, and the standard error of the difference unpaired
(independent) and paired (per-goal differences). Usage: python pairing.py [ARCHIVE] (default: this folder)."""

import glob
import json
import os
import sys

import numpy as np

from selfnav.evaluation.metrics import goal_columns, spl_terms

root = sys.argv[1] if len(sys.argv) > 1 else os.path.dirname(os.path.abspath(__file__))
for rnd in sorted(glob.glob(os.path.join(root, "house_*", "**", "random", "eval.json"), recursive=True)):
    here = os.path.dirname(os.path.dirname(rnd))
    r = spl_terms(*goal_columns(json.load(open(rnd))["goals"]))
    for m in ("sptm", "supervised_nav", "ours_sparse", "ours_dense"):
        p = os.path.join(here, m, "eval.json")
        if not os.path.exists(p):
            continue
        x = spl_terms(*goal_columns(json.load(open(p))["goals"]))
        n = len(x)
        print(f"{os.path.relpath(here, root):16s} {m:15s} corr {np.corrcoef(x, r)[0, 1]:+.2f}  SE of the difference: "
              f"unpaired {np.hypot(x.std(ddof=1), r.std(ddof=1)) / np.sqrt(n):.3f}, paired {(x - r).std(ddof=1) / np.sqrt(n):.3f}")
