"""The table of R runs in this folder: python docs/results/rnet_dev_h2/table.py RUN_NAME ... (each runs/RUN_NAME
with its history.json from `selfnav rnet train` and eval.json from `selfnav rnet eval --json`)."""

import json
import sys

print("| run | temporal accuracy | of the ceiling | temporal AUC | geodesic accuracy | geodesic AUC "
      "| R > 0.5 within 1 m | R > 0.5 at 5+ m | final training accuracy |")
print("|---|---|---|---|---|---|---|---|---|")
for run in sys.argv[1:]:
    with open(f"runs/{run}/eval.json") as f:
        res = json.load(f)
    with open(f"runs/{run}/history.json") as f:
        train_acc = json.load(f)[-1]["train_accuracy"]
    t, geo = res["temporal"], res["geodesic"]
    ceiling = t["label_ceiling"]["pair_accuracy"]
    fires = {b["from_m"]: b["fires"]["0.5"] for b in res["reach_by_distance"]["buckets"]}
    print(f"| {run} | {t['pair_accuracy']:.3f} | {t['pair_accuracy'] / ceiling:.1%} ({ceiling:.3f}) | "
          f"{t['roc_auc']:.3f} | {geo['pair_accuracy']:.3f} | {geo['roc_auc']:.3f} | {fires[0.0]:.1%} | "
          f"{fires[5.0]:.1%} | {train_acc:.3f} |")
