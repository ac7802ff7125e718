"""Goals reached per training episode of each navigator, its first 10 updates against its last 10.

    .venv/bin/python docs/results/repro_cpu4_h1213/training_goals.py [house folder]

`episode/goals_reached` counts the goals its training reward called reached (R's for Ours, within 1 m for
Supervised); `episode/oracle_goals_reached` counts those reached within 1 m, as evaluation counts them.
"""
import json
import statistics
import sys
from pathlib import Path

METHODS = ("supervised_nav", "ours_sparse", "ours_dense")
KEYS = ("episode/goals_reached", "episode/oracle_goals_reached")


def first_last(rows: list, key: str, n: int = 10) -> str:
    values = [r[key] for r in rows if key in r]
    return f"{statistics.mean(values[:n]):.2f} -> {statistics.mean(values[-n:]):.2f}"


def main(house: Path) -> None:
    for seed_dir in sorted([house, *house.glob("seed_*")]):
        for method in METHODS:
            path = seed_dir / method / "metrics.jsonl"
            if not path.exists():
                continue
            rows = [json.loads(line) for line in path.read_text().splitlines() if line.strip()]
            rows = [r for r in rows if r.get("stage") == "navigate"]
            cells = [f"{key.split('/')[1]} {first_last(rows, key)}" for key in KEYS]
            print(f"{seed_dir.name:9s} {method:15s} {len(rows)} updates: " + " | ".join(cells))


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).with_name("house_12"))
