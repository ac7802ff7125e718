"""Session 49's table: each arm's SPL by `selfnav eval`'s protocol over its training seeds, with its own goal views
and with wrong ones; the arms' difference over seeds; own - wrong per goal; success by start-goal distance.

    python docs/results/goal_reach_full/table.py runs/    # reads each run's eval.json and eval_wrong_goals.json,
                                                          # writes s49.jsonl (this folder) and prints the tables
    python docs/results/goal_reach_full/table.py s49.jsonl  # the tables again from the kept lines
"""

from __future__ import annotations

import json
import os
import sys

import numpy as np

from selfnav.evaluation.metrics import goal_columns, spl_terms, standard_error

HERE = os.path.dirname(os.path.abspath(__file__))
ARMS = {"preset": "h2_s48_s{}", "reach": "h2_s49_reach_s{}", "tau9": "h2_s49_tau9_s{}"}
"""Each arm's run folders by seed; the preset's seeds 0-2 are session 48's own runs."""
PRESET_LATE = "h2_s49_preset_s{}"  # the preset's seeds 3-4, trained in session 49
SEEDS = range(5)


def collect(runs: str) -> list[dict]:
    rows = []
    for arm, pattern in ARMS.items():
        for s in SEEDS:
            name = (PRESET_LATE if arm == "preset" and s >= 3 else pattern).format(s)
            for view, file in (("own", "eval.json"), ("wrong", "eval_wrong_goals.json")):
                p = os.path.join(runs, name, file)
                if not os.path.exists(p):
                    continue
                d = json.load(open(p))
                rows.append({"arm": arm, "seed": s, "view": view, "run": name, "spl": d["spl"],
                             "success": d["success"], "coverage_m2": d["coverage_m2"],
                             "goal_spl": [round(float(x), 4) for x in spl_terms(*goal_columns(d["goals"]))],
                             "shortest_m": [round(g["shortest_m"], 2) for g in d["goals"]]})
    return rows


def se(x) -> float:
    e = standard_error(x)
    return float("nan") if e is None else e


def main(src: str) -> int:
    if os.path.isdir(src):
        rows = collect(src)
        with open(os.path.join(HERE, "s49.jsonl"), "w") as f:
            f.writelines(json.dumps(r) + "\n" for r in rows)
    else:
        rows = [json.loads(line) for line in open(src) if line.strip()]
    get = {(r["arm"], r["seed"], r["view"]): r for r in rows}
    print("| arm | seeds | SPL %, own views (per seed) | mean ± SE | wrong views (per seed) | own - wrong, per goal |")
    print("|---|---|---|---|---|---|")
    means = {}
    for arm in ARMS:
        own = [get[arm, s, "own"] for s in SEEDS if (arm, s, "own") in get]
        wrong = [get[arm, s, "wrong"] for s in SEEDS if (arm, s, "wrong") in get]
        if not own:
            continue
        spl = [100 * r["spl"] for r in own]
        means[arm] = {r["seed"]: 100 * r["spl"] for r in own}
        d = [a - b for r in own if (arm, r["seed"], "wrong") in get
             for a, b in zip(r["goal_spl"], get[arm, r["seed"], "wrong"]["goal_spl"])]
        dd = f"{100 * np.mean(d):+.1f} ± {100 * se(d):.1f} ({len(d)} goals)" if d else ""
        ws = " / ".join(f"{100 * r['spl']:.1f}" for r in wrong)
        print(f"| {arm} | {len(own)} | {' / '.join(f'{x:.1f}' for x in spl)} | {np.mean(spl):.1f} ± {se(spl):.1f} | "
              f"{ws} | {dd} |")
    b = list(means.get("preset", {}).values())
    for arm in ARMS:
        a = list(means.get(arm, {}).values())
        if arm != "preset" and len(a) > 1 and len(b) > 1:
            print(f"\n{arm} - preset over seeds: {np.mean(a) - np.mean(b):+.1f} ± {np.hypot(se(a), se(b)):.1f} SPL "
                  "points")
    print("\n| arm | success %, goals 0-2 m | 2-4 m | 4-6 m | beyond 6 m |")
    print("|---|---|---|---|---|")
    edges = [0, 2, 4, 6, np.inf]
    for arm in ARMS:
        own = [get[arm, s, "own"] for s in SEEDS if (arm, s, "own") in get]
        cells = []
        for lo, hi in zip(edges, edges[1:]):
            ok = [g > 0 for r in own for g, m in zip(r["goal_spl"], r["shortest_m"]) if lo <= m < hi]
            cells.append(f"{100 * np.mean(ok):.0f} ({len(ok)})" if ok else "")
        if own:
            print(f"| {arm} | " + " | ".join(cells) + " |")
    return 0


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    sys.exit(main(sys.argv[1]))
