"""Sessions 49-53's table, from the evaluation JSON kept in this folder (the run folders are not kept): each arm's
SPL by `selfnav eval`'s protocol over its training seeds, with its own goal views and with wrong ones; each arm
against the preset trained on the same base; success by start-goal distance (the evaluation's 2.5 m bins).

    python docs/results/goal_reach_full/table.py

Four bases: session 48's house-2 base (the preset's seeds 0-2 are session 48's runs, their figures in
../search_prior/; seed 3 and goal_reach's seeds 0-4 in s49/); session 50's house-2 base, trained again after runs/
was lost (the preset, memory.reach_steps=2 and memory.tau_reach=0.9, in s50/, with their training rows, kept by
train_rows.py; session 52 added seeds 3-5 there); house 14's base (session 52, a house nobody had used: the
preset and memory.reach_steps=2, in h14/; seeds 3-4 from session 53); and session 53's house-2 base with a
120-degree camera (env.hfov_deg=120, the preset otherwise; its arm "120" in ../fov_h2/fov/), and session 54's
120-degree base on house 14 (../fov_h14/fov14/). Each base's folder keeps Random's figure on its eval set where it
was measured. Arms are compared within a base, but for the 120-degree bases, which have no preset arm: they are
read against the 90-degree preset of the same house, another base (ACROSS).
"""

from __future__ import annotations

import json
import os
import re
import sys

import numpy as np

from selfnav.evaluation.metrics import standard_error

HERE = os.path.dirname(os.path.abspath(__file__))
PRIOR = os.path.join(HERE, "..", "search_prior")
S48_OWN = os.path.join(PRIOR, "s48.jsonl")  # arm "ours": `selfnav eval`'s protocol on session 48's runs
S48_WRONG = os.path.join(PRIOR, "s48", "u50_s{}_wrong.json")
BASES = (("s48", "s49", ("preset", "reach")), ("s50", "s50", ("preset", "tau9", "steps2")),
         ("h14", "h14", ("preset", "steps2")), ("fov", "../fov_h2/fov", ("120",)),
         ("fov14", "../fov_h14/fov14", ("120",)))
"""Per base: its name, the folder of its evaluations (here or beside), its arms. A folder's files are named after
its last part: <part>_<arm>_s<seed>.json."""
ACROSS = {"fov": "s50", "fov14": "h14"}
"""Bases with no preset arm of their own, read against another base's preset on the same house (the same seeds,
the same goal positions; the base-to-base spread is in the difference)."""
LAST = 10
"""The training table's window: the navigation stage's last updates."""
BINS = [(0.0, 2.5), (2.5, 5.0), (5.0, 7.5), (7.5, 10.0), (10.0, None)]


def _bins_from_goals(goals: list[dict]) -> list[dict]:
    """The evaluation's distance breakdown (success per bin) from per-goal records, for session 48's rows."""
    out = []
    for lo, hi in BINS:
        ok = [g["success"] for g in goals if g["shortest_m"] >= lo and (hi is None or g["shortest_m"] < hi)]
        out.append({"from_m": lo, "count": len(ok), "success": float(np.mean(ok)) if ok else None})
    return out


def _bins(breakdown: list[dict]) -> list[dict]:
    """The evaluation's own breakdown folded into BINS (its 10-15 m and beyond-15 m bins summed)."""
    out = []
    for lo, hi in BINS:
        part = [b for b in breakdown if b["count"] and b["from_m"] >= lo and (hi is None or b["from_m"] < hi)]
        n = sum(b["count"] for b in part)
        out.append({"from_m": lo, "count": n,
                    "success": sum(b["success"] * b["count"] for b in part) / n if n else None})
    return out


def _eval(path: str) -> dict:
    try:
        d = json.load(open(path))
    except json.JSONDecodeError as e:
        raise SystemExit(f"{path}: not an evaluation's JSON ({e}); an empty file is one still being written")
    return {"spl": d["spl"], "success": d["success"], "coverage_m2": d["coverage_m2"], "bins": _bins(d["breakdown"])}


def collect() -> list[dict]:
    """One row per (base, arm, seed): own- and wrong-view evaluations where their files exist."""
    rows = []
    s48 = {json.loads(line)["run"]: json.loads(line) for line in open(S48_OWN)
           if line.strip() and json.loads(line)["arm"] == "ours"}
    for s in range(3):
        r = s48[f"runs/h2_s48_s{s}"]
        rows.append({"base": "s48", "arm": "preset", "seed": s,
                     "own": {"spl": r["spl"], "success": r["success"], "coverage_m2": r["coverage_m2"],
                             "bins": _bins_from_goals(r["goals"])},
                     "wrong": _eval(S48_WRONG.format(s))})
    for base, folder, arms in BASES:
        names = os.listdir(os.path.join(HERE, folder)) if os.path.isdir(os.path.join(HERE, folder)) else []
        part = os.path.basename(folder)
        for arm in arms:  # every seed whose own-view evaluation is in the folder, in seed order
            seeds = sorted(int(m[1]) for m in map(re.compile(rf"{part}_{arm}_s(\d+)\.json").fullmatch, names) if m)
            for s in seeds:
                own = os.path.join(HERE, folder, f"{part}_{arm}_s{s}.json")
                if os.path.getsize(own) == 0:
                    print(f"(left out: {os.path.relpath(own, HERE)} is empty, an evaluation still running)",
                          file=sys.stderr)
                    continue
                wrong = own.replace(".json", "_wrong.json")
                train = own.replace(".json", "_train.json")
                rows.append({"base": base, "arm": arm, "seed": s, "own": _eval(own),
                             "wrong": _eval(wrong) if os.path.exists(wrong) and os.path.getsize(wrong) else None,
                             "train": json.load(open(train))["rows"] if os.path.exists(train) else None})
    return rows


def _se(x) -> float:
    e = standard_error(x)
    return float("nan") if e is None else e


def main() -> int:
    rows = collect()
    print("| base | arm | seeds | SPL %, own views (per seed) | mean ± SE | wrong views (per seed) | own - wrong, "
          "over seeds |")
    print("|---|---|---|---|---|---|---|")
    groups: dict[tuple, list[dict]] = {}
    for r in rows:
        groups.setdefault((r["base"], r["arm"]), []).append(r)
    for (base, arm), rs in groups.items():
        own = [100 * r["own"]["spl"] for r in rs]
        paired = [r for r in rs if r["wrong"]]
        wrong = [100 * r["wrong"]["spl"] for r in paired]
        diff = [100 * (r["own"]["spl"] - r["wrong"]["spl"]) for r in paired]
        print(f"| {base} | {arm} | {len(rs)} | {' / '.join(f'{x:.1f}' for x in own)} | {np.mean(own):.1f} ± "
              f"{_se(own):.1f} | {' / '.join(f'{x:.1f}' for x in wrong)} | {np.mean(diff):+.1f} ± {_se(diff):.1f} |")
    print()
    for (base, arm), rs in groups.items():
        ref = groups.get((ACROSS.get(base, base), "preset"))
        if arm == "preset" or not ref:
            continue
        a = [100 * r["own"]["spl"] for r in rs]
        b = [100 * r["own"]["spl"] for r in ref]
        of = "preset" if base not in ACROSS else f"{ACROSS[base]}'s preset (another base)"
        line = f"{base}: {arm} - {of} over seeds {np.mean(a) - np.mean(b):+.1f} ± {np.hypot(_se(a), _se(b)):.1f}"
        pairs = {r["seed"]: 100 * r["own"]["spl"] for r in ref}
        d = [100 * r["own"]["spl"] - pairs[r["seed"]] for r in rs if r["seed"] in pairs]
        if len(d) > 1:
            line += f"; paired by seed ({len(d)}) {np.mean(d):+.1f} ± {_se(d):.1f}"
        print(line + " SPL points")
    for base, folder, _ in BASES:  # Random's figure on the eval set, where the base's folder keeps it
        rnd = os.path.join(HERE, folder, "base_random.json")
        if os.path.exists(rnd):
            r = _eval(rnd)
            print(f"{base}: Random on the base's eval set {100 * r['spl']:.1f} SPL, success {100 * r['success']:.0f}%")
    print("\n| base | arm | success %, goals 0-2.5 m | 2.5-5 m | 5-7.5 m | 7.5-10 m | beyond 10 m |")
    print("|---|---|---|---|---|---|---|")
    for (base, arm), rs in groups.items():
        cells = []
        for i in range(len(BINS)):
            n = sum(r["own"]["bins"][i]["count"] for r in rs)
            hit = sum(r["own"]["bins"][i]["count"] * (r["own"]["bins"][i]["success"] or 0) for r in rs)
            cells.append(f"{100 * hit / n:.0f} ({n})" if n else "")
        print(f"| {base} | {arm} | " + " | ".join(cells) + " |")
    trained = {key: [r["train"][-LAST:] for r in rs if r.get("train")] for key, rs in groups.items()}
    if any(trained.values()):
        print(f"\nTraining, the last {LAST} updates' means per episode (per seed, then the seeds' mean ± SE):\n")
        print("| base | arm | seeds | R's \"reached\" | true arrivals within 1 m | true distance at \"reached\", m "
              "| share of \"reached\" within 1 m |")
        print("|---|---|---|---|---|---|---|")
        for (base, arm), runs in trained.items():
            if not runs:
                continue
            cells = []
            for k in ("goals_reached", "oracle_goals_reached", "reached_true_m", "reached_within_1m"):
                per = [float(np.mean([row[k] for row in rows if row[k] is not None])) for rows in runs]
                cells.append(f"{np.mean(per):.2f} ± {_se(per):.2f}")
            print(f"| {base} | {arm} | {len(runs)} | " + " | ".join(cells) + " |")
    return 0


if __name__ == "__main__":
    if len(sys.argv) != 1:
        sys.exit(__doc__)
    sys.exit(main())
