"""Keeps the navigation stage's training rows of finished runs, small, beside their evaluations (the run folders are
not kept): per update, R's "reached" per episode, the true arrivals within 1 m, the goals set, the true distance at
which "reached" fired and its share within 1 m, and the sparse and dense rewards.

    python docs/results/goal_reach_full/train_rows.py runs/h2_s50_preset_s0 ... --out docs/results/goal_reach_full/s50

Each run's rows go to <out>/<run name without its house prefix, "h2_" or "h14_">_train.json; a run without
navigation rows is an error.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import sys

KEYS = ("episode/goals_reached", "episode/oracle_goals_reached", "episode/goals_set", "episode/reached_true_m",
        "episode/reached_within_1m", "reward/sparse_nav", "reward/dense_nav")


def _short(v):
    return round(v, 4) if isinstance(v, float) else v


def navigation_rows(metrics_path: str) -> list[dict]:
    """The navigation stage's rows of a metrics.jsonl, each cut to the update and KEYS (named without their
    "episode/" or "reward/")."""
    rows = []
    with open(metrics_path) as f:
        for n, line in enumerate(f, 1):
            try:
                row = json.loads(line)
            except json.JSONDecodeError as e:
                raise ValueError(f"{metrics_path}: line {n} is not JSON ({e})") from None
            if row.get("stage") == "navigate" and "update" in row and "episode/goals_set" in row:
                rows.append({"update": row["update"], **{k.split("/")[1]: _short(row.get(k)) for k in KEYS}})
    return rows


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("runs", nargs="+", help="run folders, each with a metrics.jsonl")
    ap.add_argument("--out", required=True, help="folder for <name>_train.json")
    a = ap.parse_args(argv)
    for run in a.runs:
        path = os.path.join(run, "metrics.jsonl")
        if not os.path.exists(path):
            sys.exit(f"{run}: no metrics.jsonl")
        try:
            rows = navigation_rows(path)
        except ValueError as e:
            sys.exit(str(e))
        if not rows:
            sys.exit(f"{path}: no navigation-stage rows")
        name = re.sub(r"^h\d+_", "", os.path.basename(os.path.normpath(run)))
        with open(os.path.join(a.out, f"{name}_train.json"), "w") as f:  # a row a line
            f.write('{"run": %s, "rows": [\n%s\n]}\n' % (json.dumps(run), ",\n".join(map(json.dumps, rows))))
        print(f"{name}: {len(rows)} rows")
    return 0


if __name__ == "__main__":
    sys.exit(main())
