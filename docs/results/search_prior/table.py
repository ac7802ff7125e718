"""Table of search_prior.py's JSON lines: per arm, SPL and success (mean over its evaluations, each an agent seed on
one run), coverage, how often each prior banned an action, and, against a reference arm of the same agent, the
per-goal SPL difference (mean ± standard error over every goal of every paired evaluation: same run, same seed).

    python docs/results/search_prior/table.py FILE.jsonl...
"""

from __future__ import annotations

import argparse
import json
from collections import defaultdict

import numpy as np


def goal_spl(g: dict) -> float:
    return float(g["success"]) * g["shortest_m"] / max(g["shortest_m"], g["walked_m"], 1e-9)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("files", nargs="+")
    a = ap.parse_args(argv)
    rows = [json.loads(line) for f in a.files for line in open(f) if line.strip()]
    by = defaultdict(list)
    for r in rows:
        by[r["arm"]].append(r)
    key = lambda r: (r["run"], r["seed"])  # noqa: E731
    print("| arm | evaluations | SPL % | success % | coverage m² | banned: reversal / blocked, % of steps | "
          "SPL - no prior, per goal |")
    print("|---|---|---|---|---|---|---|")
    for arm in sorted(by, key=lambda s: (s.split("_")[0], len(s), s)):
        rs = by[arm]
        kind = arm.split("_")[0]
        c = [r["prior"] for r in rs]
        steps = sum(x["steps"] for x in c) or 1
        ban = " / ".join(f"{100 * sum(x[k] for x in c) / steps:.1f}" for k in ("reversal_banned", "blocked_banned"))
        diff = ""
        if arm != kind:
            ref = {key(r): r for r in by.get(kind, [])}
            d = [goal_spl(g) - goal_spl(h) for r in rs if key(r) in ref
                 for g, h in zip(r["goals"], ref[key(r)]["goals"])]
            if d:
                diff = f"{100 * np.mean(d):+.1f} ± {100 * np.std(d, ddof=1) / np.sqrt(len(d)):.1f} ({len(d)} goals)"
        spl = [100 * r["spl"] for r in rs]
        print(f"| {arm} | {len(rs)} | {np.mean(spl):.1f} ({' / '.join(f'{x:.1f}' for x in spl)}) | "
              f"{100 * np.mean([r['success'] for r in rs]):.0f} | {np.mean([r['coverage_m2'] for r in rs]):.1f} | "
              f"{ban} | {diff} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
