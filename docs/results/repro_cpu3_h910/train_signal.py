"""Does each navigator's training signal rise over its 50 navigation updates? Reads the archived metrics rows of
reproductions (no training): per method, the first and last 10 updates' mean of the goals its own reward counts
per episode (R's "reached" for Ours, the oracle's within-1-m for Supervised) and of the true goals reached within
1 m, over every house and seed of the folders given; then the learning curves' small evaluations (SPL on a few
fixed goals at updates 0, 10, ..., 50; `curve.json`), averaged the same way.

    python docs/results/repro_cpu3_h910/train_signal.py docs/results/repro_cpu2_h78 docs/results/repro_cpu3_h910
"""
import glob
import json
import os
import sys

import numpy as np

from selfnav.evaluation.metrics import standard_error as se
from selfnav.evaluation.report import _metric_rows
from selfnav.runtime.reproduce import seed_folder

OWN = {"ours_sparse": "episode/goals_reached", "ours_dense": "episode/goals_reached",
       "supervised_nav": "episode/oracle_goals_reached"}
TRUE = "episode/oracle_goals_reached"


def houses(folder: str) -> list[str]:
    return sorted(os.path.basename(d)[len("house_"):] for d in glob.glob(os.path.join(folder, "house_*")))


def curves(folder: str, method: str) -> list[dict]:
    """Every house's and seed's curve.json of the method, seeds in order until one is missing."""
    out = []
    for h in houses(folder):
        seed = 0
        while os.path.exists(path := os.path.join(seed_folder(os.path.join(folder, f"house_{h}"), seed), method,
                                                  "curve.json")):
            out.append(json.load(open(path)))
            seed += 1
    return out


def ends(rows: list[dict], key: str, n: int = 10) -> tuple[float, float]:
    v = [r[key] for r in rows if r.get("stage") == "navigate" and key in r]
    return float(np.mean(v[:n])), float(np.mean(v[-n:]))


def main(folders: list[str]) -> None:
    print("| method | runs | own reward's goals/episode, first 10 -> last 10 updates | true goals (<= 1 m)/episode |")
    print("|---|---|---|---|")
    for m, own in OWN.items():
        runs = [rows for f in folders for rows in _metric_rows(f, houses(f), m)]
        a = np.array([ends(rows, own) for rows in runs])
        t = np.array([ends(rows, TRUE) for rows in runs])
        print(f"| {m} | {len(runs)} | {a[:, 0].mean():.2f} -> {a[:, 1].mean():.2f} "
              f"(change {np.mean(a[:, 1] - a[:, 0]):+.2f} ± {se(a[:, 1] - a[:, 0]):.2f}) | "
              f"{t[:, 0].mean():.2f} -> {t[:, 1].mean():.2f} "
              f"(change {np.mean(t[:, 1] - t[:, 0]):+.2f} ± {se(t[:, 1] - t[:, 0]):.2f}) |")
    print()
    print("| method | runs | SPL % at update 0 / 10 / 20 / 30 / 40 / 50 | update 50 minus update 0 |")
    print("|---|---|---|---|")
    for m in OWN:
        cs = [c for f in folders for c in curves(f, m)]
        updates = sorted({int(u) for c in cs for u in c})
        a = 100 * np.array([[c[str(u)]["spl"] for u in updates] for c in cs])
        print(f"| {m} | {len(a)} | {' / '.join(f'{v:.1f}' for v in a.mean(0))} | "
              f"{np.mean(a[:, -1] - a[:, 0]):+.1f} ± {se(a[:, -1] - a[:, 0]):.1f} |")


if __name__ == "__main__":
    main(sys.argv[1:] or ["docs/results/repro_cpu2_h78", "docs/results/repro_cpu3_h910"])
