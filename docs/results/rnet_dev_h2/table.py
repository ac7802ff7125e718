"""The table of R runs in this folder: python docs/results/rnet_dev_h2/table.py RUN_NAME ... (each runs/RUN_NAME
with its history.json from `selfnav rnet train` and eval.json from `selfnav rnet eval --json`)."""

import json, sys
print("| run | temporal accuracy | of the ceiling | temporal AUC | geodesic accuracy | geodesic AUC | R > 0.5 within 1 m | R > 0.5 at 5+ m | final training accuracy |")
print("|---|---|---|---|---|---|---|---|---|")
for r in sys.argv[1:]:
    d = json.load(open(f"runs/{r}/eval.json")); t = d["temporal"]; h = json.load(open(f"runs/{r}/history.json"))
    b = {x["from_m"]: x["fires"]["0.5"] for x in d["reach_by_distance"]["buckets"]}
    print(f"| {r} | {t['pair_accuracy']:.3f} | {t['pair_accuracy']/t['label_ceiling']['pair_accuracy']:.1%} ({t['label_ceiling']['pair_accuracy']:.3f}) | "
          f"{t['roc_auc']:.3f} | {d['geodesic']['pair_accuracy']:.3f} | {d['geodesic']['roc_auc']:.3f} | {b[0.0]:.1%} | {b[5.0]:.1%} | {h[-1]['train_accuracy']:.3f} |")
