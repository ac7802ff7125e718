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

OWN = {"ours_sparse": "episode/goals_reached", "ours_dense": "episode/goals_reached",
       "supervised_nav": "episode/oracle_goals_reached"}
TRUE = "episode/oracle_goals_reached"


def runs(folder: str, method: str, name: str = "metrics.jsonl") -> list[str]:
    return sorted(glob.glob(os.path.join(folder, "house_*", method, name))
                  + glob.glob(os.path.join(folder, "house_*", "seed_*", method, name)))


def ends(path: str, key: str, n: int = 10) -> tuple[float, float]:
    rows = [json.loads(line) for line in open(path)]
    v = [r[key] for r in rows if r.get("stage") == "navigate" and key in r]
    return float(np.mean(v[:n])), float(np.mean(v[-n:]))


def main(folders: list[str]) -> None:
    print("| method | runs | own reward's goals/episode, first 10 -> last 10 updates | true goals (<= 1 m)/episode |")
    print("|---|---|---|---|")
    for m, own in OWN.items():
        paths = [p for f in folders for p in runs(f, m)]
        a = np.array([ends(p, own) for p in paths])
        t = np.array([ends(p, TRUE) for p in paths])
        print(f"| {m} | {len(paths)} | {a[:, 0].mean():.2f} -> {a[:, 1].mean():.2f} "
              f"(change {np.mean(a[:, 1] - a[:, 0]):+.2f} ± {se(a[:, 1] - a[:, 0]):.2f}) | "
              f"{t[:, 0].mean():.2f} -> {t[:, 1].mean():.2f} "
              f"(change {np.mean(t[:, 1] - t[:, 0]):+.2f} ± {se(t[:, 1] - t[:, 0]):.2f}) |")
    print()
    print("| method | runs | SPL % at update 0 / 10 / 20 / 30 / 40 / 50 | update 50 minus update 0 |")
    print("|---|---|---|---|")
    for m in OWN:
        curves = [json.load(open(p)) for f in folders for p in runs(f, m, "curve.json")]
        updates = sorted({int(u) for c in curves for u in c})
        a = 100 * np.array([[c[str(u)]["spl"] for u in updates] for c in curves])
        print(f"| {m} | {len(a)} | {' / '.join(f'{v:.1f}' for v in a.mean(0))} | "
              f"{np.mean(a[:, -1] - a[:, 0]):+.1f} ± {se(a[:, -1] - a[:, 0]):.1f} |")


if __name__ == "__main__":
    main(sys.argv[1:] or ["docs/results/repro_cpu2_h78", "docs/results/repro_cpu3_h910"])
