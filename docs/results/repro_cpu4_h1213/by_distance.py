"""Success and SPL per method in start-goal distance bands, from a reproduction's report.json.

    .venv/bin/python docs/results/repro_cpu4_h1213/by_distance.py [report.json]

Each method's goals are split at its own shortest start-goal path: a goal's start is where that method's agent
stood (after its exploration, or at the previous goal), so rows are not paired across methods.
"""
import json
import sys
from pathlib import Path

from selfnav.evaluation.metrics import breakdown, goal_columns

BANDS = (0.0, 5.0, 7.0, float("inf"))


def main(path: Path) -> None:
    per_goal = json.loads(path.read_text())["per_goal"]
    for method, rows in per_goal.items():
        cells = []
        for b in breakdown(*goal_columns(rows), buckets=BANDS):
            band = f"{b['from_m']:g}-{b['to_m']:g} m" if b["to_m"] else f">= {b['from_m']:g} m"
            if not b["count"]:
                cells.append(f"{band}: none")
                continue
            cells.append(f"{band}: n={b['count']} success {100 * b['success']:.0f}% SPL {100 * b['spl']:.1f}")
        print(f"{method:15s}", " | ".join(cells))


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).with_name("report.json"))
