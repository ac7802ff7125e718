"""Every untouched house of the cpu reproductions side by side, and the paper's claims over all of them.

    .venv/bin/python docs/results/untouched_houses.py [--metric success] [report.json ...]

Reads each reproduction's report.json (by default houses 7-8, 9-10 and 12-13) and prints, per house, each method's
mean SPL (or, with `--metric success`, success rate: how much of an SPL ratio is reaching more goals, and how much
reaching them by shorter paths) over its finished seeds, then the claims over the houses: each house weighs the
same, and the error of a ratio of means is the spread between houses (a house is the unit that was not tuned on), by
the delta method.
The reproductions differ in R's training (6, 9, then 12 epochs with a decaying rate); their navigation settings
are the same (the ours_dense config.json files differ only there and in knobs added later, present at their off
defaults). A house with fewer finished seeds is listed with its count.
"""
import argparse
import json
from pathlib import Path

from selfnav.evaluation.metrics import paired_ratio_se

HERE = Path(__file__).parent
DEFAULT = [HERE / d / "report.json" for d in ("repro_cpu2_h78", "repro_cpu3_h910", "repro_cpu4_h1213")]
METHODS = ("random", "goal_blind", "sptm", "supervised_nav", "ours_sparse", "ours_dense")
CLAIMS = (("supervised_nav", "random", 1.5), ("ours_sparse", "random", 1.5),
          ("ours_dense", "ours_sparse", 1.0), ("ours_dense", "random", 2.0),
          # not targets: the paper's ordering one step at a time, and Ours-dense against two more
          ("ours_sparse", "supervised_nav", 1.0), ("supervised_nav", "sptm", 1.0), ("sptm", "random", 1.0),
          ("ours_dense", "supervised_nav", 1.0),
          ("ours_dense", "goal_blind", 1.0))  # does the navigator use its goal at all?


def house_seeds(paths, metric="spl"):
    """{house: {method: [`metric` of each finished seed]}} over every report, in the order given."""
    houses = {}
    for path in paths:
        for house, methods in json.loads(Path(path).read_text())["per_seed"].items():
            houses[house] = {m: [row[metric] for row in methods[m] if row[metric] is not None] for m in METHODS}
    return houses


def mean(xs):
    return sum(xs) / len(xs)


def main(paths, metric="spl") -> None:
    houses = house_seeds(paths, metric)
    print(f"{metric} (%)")
    print("house  seeds  " + "  ".join(f"{m:>14s}" for m in METHODS))
    for house, h in houses.items():
        print(f"{house:>5s}  {len(h['ours_dense']):5d}  " + "  ".join(f"{100 * mean(h[m]):14.1f}" for m in METHODS))
    print(f"\nover {len(houses)} houses, each weighing the same (error: spread between houses):")
    for num, den, goal in CLAIMS:
        ratio, se = paired_ratio_se([mean(h[num]) for h in houses.values()], [mean(h[den]) for h in houses.values()])
        margin = (ratio - goal) / se if se > 0 else float("nan")  # nan > 0 is False
        print(f"  {num} / {den}: {ratio:.2f}x ± {se:.2f} (against {goal:g}x: {margin:+.1f} SE)")


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("reports", nargs="*", type=Path, help="report.json files (default: houses 7-8, 9-10, 12-13)")
    ap.add_argument("--metric", choices=("spl", "success"), default="spl", help="what each claim compares")
    a = ap.parse_args()
    main(a.reports or DEFAULT, a.metric)
