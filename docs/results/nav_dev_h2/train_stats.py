"""Prints what each navigation run's training did, from its metrics.jsonl: python docs/results/nav_dev_h2/
train_stats.py RUN ... (true-goal arrivals per episode over the first and last 10 updates, entropy at the start
and end, the mean KL of updates whose batch held no arrival against those that held one, and the dense reward an
episode earned over the first and last 10 updates, and from session 32 on the mean true distance of a training goal
when it was set, episode/goal_true_m, over the whole stage)."""

import json
import os
import sys

import numpy as np

print("| run | arrivals/episode, updates 1-10 | 41-50 | entropy first / last | KL, no-arrival batches | KL, others | "
      "dense reward/episode, 1-10 / 41-50 | goal set at, m |")
print("|---|---|---|---|---|---|---|---|")
for run in sys.argv[1:]:
    rows = [json.loads(line) for line in open(os.path.join(run, "metrics.jsonl"))]
    nav = [r for r in rows if r.get("stage") == "navigate" and "episode/oracle_goals_reached" in r]
    if not nav:
        print(f"| {run} | no navigation rows with true arrivals | | | | | | |")
        continue
    hits = np.array([r["episode/oracle_goals_reached"] for r in nav])
    cells = [f"{hits[:10].mean():.2f}", f"{hits[-10:].mean():.2f}"]
    if all("losses/entropy" in r for r in nav):  # an archive's metrics keep only episode/ and reward/ columns
        kl, quiet = np.array([r["losses/approx_kl"] for r in nav]), hits == 0
        cells += [f"{nav[0]['losses/entropy']:.2f} / {nav[-1]['losses/entropy']:.2f}",
                  f"{kl[quiet].mean() if quiet.any() else float('nan'):.4f} ({quiet.sum()})",
                  f"{kl[~quiet].mean() if (~quiet).any() else float('nan'):.4f} ({(~quiet).sum()})"]
    else:
        cells += ["—", "—", "—"]
    dense = np.array([r.get("reward/dense_nav", np.nan) for r in nav])
    cells.append(f"{np.nanmean(dense[:10]):.2f} / {np.nanmean(dense[-10:]):.2f}" if np.isfinite(dense).any() else "—")
    away = np.array([r.get("episode/goal_true_m", np.nan) for r in nav])  # runs before session 32 lack it
    cells.append(f"{np.nanmean(away):.2f}" if np.isfinite(away).any() else "—")
    print(f"| {run} | " + " | ".join(cells) + " |")
