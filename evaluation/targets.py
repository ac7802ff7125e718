"""The targets a reproduction at the cpu scale is held to (issue 12), checked on a report's figures.

Each target is a measured figure against a goal: whether it holds, how far short of the goal it falls, in the
figure's own unit (0 when it holds), and for the SPL and coverage ones the margin in standard errors as in the
paper's checks. The SPL and coverage targets are ratios of means (Supervised / Random >= 1.5, ...); R's are its
temporal pair accuracy as a share of the label ceiling (>= 0.97) and its geodesic ROC AUC (>= 0.95), means over
houses and seeds; the time target is the slowest house and seed of every method (<= 2.5 h).
"""

from __future__ import annotations

import re

from selfnav.evaluation.metrics import margin_se

SEED_PART = re.compile(r"\(seed (\d+)\)$")
TIME_GOAL_H = 2.5


def seed_seconds(parts: dict) -> dict[int, float]:
    """A house's timings ({part: s}) summed per seed: a part named '... (seed s)' is seed s's, any other seed 0's
    (seed 0's parts carry no suffix, and the house's memory graph is measured on seed 0's runs)."""
    out: dict[int, float] = {}
    for part, sec in parts.items():
        m = SEED_PART.search(part)
        s = int(m.group(1)) if m else 0
        out[s] = out.get(s, 0.0) + float(sec)
    return out


def _ratio(a, b):
    return None if a is None or b is None or b == 0 else a / b


def _row(target: str, value, goal: float, unit: str, margin=None) -> dict:
    holds = None if value is None else value >= goal
    return {"target": target, "value": value, "goal": goal, "unit": unit, "holds": holds,
            "short_by": None if value is None else max(0.0, goal - value), "margin_se": margin}


def scale_targets(table: dict, coverage: dict, table_se: dict, coverage_se: dict, rnet: dict,
                  timings: dict) -> list[dict]:
    """table/table_se: the report's SPL means ({"spl": {method: {"mean": v}}}); coverage/coverage_se likewise;
    rnet: the report's `rnet_table` (its "mean" row); timings: {house: {part: s}}."""
    spl = {m: v["mean"] for m, v in table["spl"].items()}
    se = {m: (table_se or {}).get("spl", {}).get(m, {}).get("mean") for m in spl}
    cov = {m: v["mean"] for m, v in coverage.items()}
    cse = {m: (coverage_se or {}).get(m, {}).get("mean") for m in cov}
    rows = []
    for a, b, k, name in (("supervised_nav", "random", 1.5, "SPL Supervised / Random"),
                          ("ours_sparse", "random", 1.5, "SPL Ours-sparse / Random"),
                          ("ours_dense", "ours_sparse", 1.0, "SPL Ours-dense / Ours-sparse"),
                          ("ours_dense", "random", 2.0, "SPL Ours-dense / Random (the paper's claim)")):
        rows.append(_row(name, _ratio(spl.get(a), spl.get(b)), k, "x",
                         margin_se(spl.get(a), spl.get(b), se.get(a), se.get(b), k)))
    rows.append(_row("coverage Ours / supervised topline", _ratio(cov.get("ours_dense"), cov.get("supervised_explore")),
                     0.9, "x", margin_se(cov.get("ours_dense"), cov.get("supervised_explore"), cse.get("ours_dense"),
                                         cse.get("supervised_explore"), 0.9)))
    ec = _ratio(cov.get("ours_dense"), cov.get("ec"))
    row = _row("coverage Ours / EC (above 1)", ec, 1.0, "x",
               margin_se(cov.get("ours_dense"), cov.get("ec"), cse.get("ours_dense"), cse.get("ec")))
    row["holds"] = None if ec is None else ec > 1.0  # strictly above EC
    rows.append(row)
    q = (rnet or {}).get("mean", {})
    rows.append(_row("R temporal accuracy / label ceiling", q.get("of_ceiling"), 0.97, "x"))
    rows.append(_row("R geodesic ROC AUC", q.get("geodesic_auc"), 0.95, ""))
    per_seed = [s for parts in (timings or {}).values() for s in seed_seconds(parts).values()]
    worst_h = max(per_seed) / 3600 if per_seed else None
    # a time goal is a ceiling: value <= goal holds, short_by is how far over it the slowest house and seed went
    row = {"target": "hours per house and seed (the slowest; at most)", "value": worst_h, "goal": TIME_GOAL_H,
           "unit": "h", "holds": None if worst_h is None else worst_h <= TIME_GOAL_H,
           "short_by": None if worst_h is None else max(0.0, worst_h - TIME_GOAL_H), "margin_se": None}
    rows.append(row)
    return rows


def _digits(row: dict) -> int:
    """Decimals for a row's figures: 2, or as many more (up to 4) as a missed target needs for its figure not to
    print as its goal and its shortfall not as 0 (0.967 against 0.97 is "0.967x", short by "0.003x")."""
    digits = 2
    while (row["holds"] is False and digits < 4
           and (f"{row['short_by']:.{digits}f}" == f"{0:.{digits}f}"
                or f"{row['value']:.{digits}f}" == f"{row['goal']:.{digits}f}")):
        digits += 1
    return digits


def targets_markdown(rows: list[dict]) -> list[str]:
    """The report's section of the targets, one row each."""
    lines = ["## Targets at the cpu scale (issue 12)", "",
             "Ratios of the means above (R's: means over houses and seeds); 'short by' is how far the figure falls "
             "short of its goal (for the time, how far over it), in the figure's unit; margin as in the claims.", "",
             "| target | measured | goal | holds | short by | margin (SE) |", "|---|---|---|---|---|---|"]
    for r in rows:
        digits = _digits(r)
        fmt = (lambda v: "—" if v is None else f"{v:.{digits}f}{r['unit']}")
        op = "<=" if r["unit"] == "h" else ">="
        holds = "—" if r["holds"] is None else ("yes" if r["holds"] else "no")
        margin = "—" if r["margin_se"] is None else f"{r['margin_se']:+.1f}"
        lines.append(f"| {r['target']} | {fmt(r['value'])} | {op} {r['goal']:g}{r['unit']} | {holds} | "
                     f"{fmt(r['short_by'])} | {margin} |")
    return lines
