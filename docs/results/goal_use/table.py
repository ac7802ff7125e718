"""The table of goal_use.py's lines: SPL and success of each evaluation with its standard error over the 100 goals,
and per method the mean over agent seeds of the true-goal and the wrong-goal evaluations.

    python docs/results/goal_use/table.py docs/results/goal_use/*.jsonl
"""

from __future__ import annotations

import json
import sys
from collections import defaultdict

import numpy as np

from selfnav.evaluation.metrics import spl_terms, standard_error


def main() -> int:
    rows = [json.loads(line) for path in sys.argv[1:] for line in open(path) if line.startswith("{")]
    print("| method | agent seed | goals shown | SPL % | success % |")
    print("|---|---|---|---|---|")
    means = defaultdict(list)
    for r in sorted(rows, key=lambda r: (r["method"], r["wrong_goals"], r["agent_seed"])):
        s, l, d = (np.array(c, float) for c in zip(*r["goals"]))
        terms = spl_terms(s, l, d)
        assert abs(terms.mean() - r["spl"]) < 1e-3, r["method"]
        shown = "none" if r["method"] in ("random", "goal_blind") else "wrong" if r["wrong_goals"] else "true"
        print(f"| {r['method']} | {r['agent_seed']} | {shown} | {100 * terms.mean():.1f} ± "
              f"{100 * standard_error(terms):.1f} | {100 * s.mean():.0f} ± {100 * standard_error(s):.0f} |")
        means[(r["method"], shown)].append(terms.mean())
    print()
    for (method, shown), v in sorted(means.items()):
        print(f"{method} {shown} goals: mean SPL {100 * np.mean(v):.1f} % over {len(v)} agent seeds "
              f"({', '.join(f'{100 * x:.1f}' for x in v)})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
