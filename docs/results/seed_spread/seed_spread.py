"""Where does a navigator's seed-to-seed spread come from? Reads the archives of the three cpu reproductions on
untouched houses (no training). Ours-dense, Ours-sparse and the goal-blind explorer of one seed share that seed's
stages 1-2 (R and the exploration policy), and only the navigators train a stage 3. Per house-seed: each method's
SPL, the explorer's coverage, R's accuracy as a share of its label ceiling and R's geodesic AUC. Each figure has its
house's mean over seeds taken away (so the houses' differences drop out), and the Pearson correlations between
those deviations are printed over the 18 house-seeds. With 18 house-seeds, 6 house means taken away and 28 pairs,
chance alone gives |r| near 0.5 somewhere, so the pairs named in PAIRS get an exact permutation p-value: one figure's
seeds are permuted within each house, over all 6^6 orders, and p is the share of orders with |r| at least the one
measured.

    .venv/bin/python docs/results/seed_spread/seed_spread.py
"""
import glob
import itertools
import json
import os

import numpy as np

from selfnav.runtime.reproduce import seed_folder

HERE = os.path.dirname(os.path.abspath(__file__))
FOLDERS = [os.path.join(HERE, "..", d) for d in ("repro_cpu2_h78", "repro_cpu3_h910", "repro_cpu4_h1213")]
SEEDS = 3
PAIRS = [("ours_dense", "r_of_ceiling"), ("ours_dense", "coverage"), ("ours_sparse", "r_of_ceiling"),
         ("random", "r_of_ceiling"), ("ours_dense", "ours_sparse")]


def row(folder: str) -> dict:
    ev = lambda m: json.load(open(os.path.join(folder, m, "eval.json")))  # noqa: E731
    q = json.load(open(os.path.join(folder, "ours_dense", "rnet_eval.json")))
    t = q["temporal"]
    return {"ours_dense": ev("ours_dense")["spl"], "ours_sparse": ev("ours_sparse")["spl"],
            "goal_blind": ev("goal_blind")["spl"], "random": ev("random")["spl"],
            "supervised_nav": ev("supervised_nav")["spl"], "coverage": ev("ours_dense")["coverage_m2"],
            "r_of_ceiling": t["pair_accuracy"] / t["label_ceiling"]["pair_accuracy"],
            "r_geodesic_auc": q["geodesic"]["roc_auc"]}


def permutation_p(a: np.ndarray, b: np.ndarray, n_houses: int) -> float:
    """Share of the within-house orders of b whose |Pearson r| with a reaches the measured one (exact)."""
    r0 = abs(np.corrcoef(a, b)[0, 1])
    orders = list(itertools.permutations(range(SEEDS)))
    hits = total = 0
    for combo in itertools.product(orders, repeat=n_houses):
        idx = [h * SEEDS + i for h, o in enumerate(combo) for i in o]
        hits += abs(np.corrcoef(a, b[idx])[0, 1]) >= r0 - 1e-12
        total += 1
    return hits / total


def main():
    rows, names = [], []
    for f in FOLDERS:
        for h in sorted(glob.glob(os.path.join(f, "house_*"))):
            per = [row(seed_folder(h, s)) for s in range(SEEDS)]
            means = {k: np.mean([r[k] for r in per]) for k in per[0]}
            rows += [{k: r[k] - means[k] for k in r} for r in per]
            names += [f"{os.path.basename(h)} seed {s}" for s in range(SEEDS)]
    keys = list(rows[0])
    x = np.array([[r[k] for k in keys] for r in rows])
    print(f"{len(rows)} house-seeds; deviations from each house's mean over its seeds")
    scale = [1 if k in ("coverage", "r_geodesic_auc") else 100 for k in keys]  # SPL and R's share in points
    sds = [f"{k} {x[:, i].std(ddof=1) * scale[i]:.2f}" for i, k in enumerate(keys)]
    print("SD of the deviations:", ", ".join(sds), "(SPL and R in points, coverage in m²)")
    c = np.corrcoef(x.T)
    print("\nPearson r of the deviations")
    print(f"{'':>16}" + "".join(f"{k[:12]:>14}" for k in keys))
    for i, k in enumerate(keys):
        print(f"{k:>16}" + "".join(f"{c[i, j]:>14.2f}" for j in range(len(keys))))
    print("\nexact within-house permutation p (two-sided, |r|)")
    for a, b in PAIRS:
        i, j = keys.index(a), keys.index(b)
        print(f"  {a} ~ {b}: r {c[i, j]:.2f}, p {permutation_p(x[:, i], x[:, j], len(rows) // SEEDS):.4f}")


if __name__ == "__main__":
    main()
