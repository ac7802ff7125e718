"""Prints the table of this folder's README from the runs' eval files: python docs/results/nav_dev_h2/table.py
RUN_EVAL.json ... (SPL and success with one standard error over goals; against the first file, on the same goals,
the SPL ratio and the paired difference in SPL points with its standard error; and the median of walked / shortest
path over the goals each run reached, how direct its successes were)."""

import json
import sys

import numpy as np

from selfnav.evaluation.metrics import goal_columns, spl_terms, standard_error

rows = []
for path in sys.argv[1:]:
    r = json.load(open(path))
    s, l, d = goal_columns(r["goals"])
    spl = spl_terms(s, l, d)
    ok = [di / li for si, li, di in zip(s, l, d) if si and li > 0]
    rows.append((path, spl, np.asarray(s, float), r.get("coverage_m2"), float(np.median(ok)) if ok else None))
base = rows[0][1]
print("| run | SPL % | success % | SPL / first | SPL - first (paired) | coverage m² | walked / shortest |\n"
      "|---|---|---|---|---|---|---|")
for path, spl, s, cov, ratio in rows:
    diff = 100 * (spl - base)
    print(f"| {path} | {100 * spl.mean():.1f} ± {100 * standard_error(spl):.1f} | {100 * s.mean():.0f} ± "
          f"{100 * standard_error(s):.0f} | {spl.mean() / base.mean():.2f} | {diff.mean():+.1f} ± "
          f"{standard_error(diff) or 0:.1f} | {cov:.1f} | {'none' if ratio is None else f'{ratio:.1f}x'} |")
