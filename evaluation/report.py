"""The reproduction report: the paper's table (SPL and success, methods x houses + mean), the distance breakdown,
coverage curves over training, the continuous-versus-discrete ablation, as report.json, report.md and PNG plots."""

from __future__ import annotations

import glob
import hashlib
import json
import os

import numpy as np

from selfnav.agent.config import Config
from selfnav.evaluation import metrics
from selfnav.evaluation.metrics import breakdown, goal_columns, margin_se, seeded_standard_error, spl_terms
from selfnav.evaluation.targets import scale_targets, targets_markdown
from selfnav.storage.atomic import atomic_write_text

NAV_ROWS = ("random", "goal_blind", "wrong_goals", "sptm", "supervised_nav", "ours_sparse", "ours_dense")
EXPLORE_ROWS = ("random", "ec", "no_memory", "ours_dense", "supervised_explore")
LABELS = {"sptm": "SPTM", "ours_dense": "Ours-dense", "ours_sparse": "Ours-sparse", "supervised_nav": "Supervised", "random": "Random",
          "goal_blind": "Explorer, goal ignored", "wrong_goals": "Ours-dense, wrong goals",
          "ec": "EC", "no_memory": "No memory (discrete)", "supervised_explore": "Supervised (oracle)"}


def _mean(xs):
    xs = [x for x in xs if x is not None and np.isfinite(x)]
    return float(np.mean(xs)) if xs else None


def _metric_rows(out: str, houses, method: str) -> list[list[dict]]:
    """Per run of the method (each house, each seed): its metrics.jsonl rows."""
    paths = [p for h in houses for p in [os.path.join(out, f"house_{h}", method, "metrics.jsonl"),
                                         *sorted(glob.glob(os.path.join(out, f"house_{h}", "seed_*", method,
                                                                        "metrics.jsonl")))]]
    return [[json.loads(line) for line in open(p)] for p in paths if os.path.exists(p)]


NAV_CURVE_ROWS = ("ours_dense", "ours_sparse", "supervised_nav")
TRAINED_ON = {"ours_dense": ("sparse_nav", "dense_nav"), "ours_sparse": ("sparse_nav",),
              "supervised_nav": ("oracle_goal",)}


def nav_curves(out: str, houses, snapshots: dict | None) -> dict:
    """Per navigation method: the snapshots' SPL and success on the curve goals (mean over houses and seeds, at the
    updates every run has), and over training updates its own reward and the true goal arrivals per episode."""
    res = {}
    for m in NAV_CURVE_ROWS:
        runs = [c[m] for h in houses for c in (snapshots or {}).get(h, []) if m in c]
        common = sorted(set.intersection(*[set(map(int, c)) for c in runs])) if runs else []
        rows = [[r for r in rs if r["stage"] == "navigate"] for rs in _metric_rows(out, houses, m)]
        rows = [rs for rs in rows if rs]
        n = min((len(rs) for rs in rows), default=0)
        res[m] = {"update": common,
                  "spl": [float(np.mean([c[str(u)]["spl"] for c in runs])) for u in common],
                  "success": [float(np.mean([c[str(u)]["success"] for c in runs])) for u in common],
                  "train_update": list(range(1, n + 1)),
                  "train_reward": [float(np.mean([sum(rs[i].get(f"reward/{s}") or 0.0 for s in TRAINED_ON[m])
                                                  for rs in rows])) for i in range(n)],
                  "true_arrivals": [_mean(rs[i].get("episode/oracle_goals_reached") for rs in rows) for i in range(n)]}
    return res


def _curves(out: str, houses, method: str, key: str) -> list[list[float]]:
    """Per house: the metric over the exploration stage's updates."""
    return [[r[key] for r in rows if r["stage"] == "explore" and r.get(key) is not None]
            for rows in _metric_rows(out, houses, method)]


def _stage_steps(out: str, houses, method: str = "ours_dense") -> list[int]:
    """Environment steps into the exploration stage at each of its updates (the first house's run)."""
    for rows in _metric_rows(out, houses, method)[:1]:
        start = [r["env_steps"] for r in rows if r["stage"] == "rnet"]
        return [r["env_steps"] - (start[-1] if start else 0) for r in rows if r["stage"] == "explore"]
    return []


def _avg_curve(curves):
    if not curves or not all(curves):
        return []
    n = min(len(c) for c in curves)
    return [float(np.mean([c[i] for c in curves])) for i in range(n)]


def paper_checks(table: dict, coverage: dict, table_se: dict | None = None, coverage_se: dict | None = None
                 ) -> list[dict]:
    """The paper's claims (section 4) checked on the mean SPL and coverage: each with the measured values, whether
    it holds (None when a value is missing) and `margin_se`, the margin (left minus right side) in standard errors
    (None without errors)."""
    spl = {m: table["spl"].get(m, {}).get("mean") for m in NAV_ROWS}  # a reference row may be absent
    cov = {m: coverage[m]["mean"] for m in EXPLORE_ROWS}
    spl_se = {m: (table_se or {}).get("spl", {}).get(m, {}).get("mean") for m in NAV_ROWS}
    cov_se = {m: (coverage_se or {}).get(m, {}).get("mean") for m in EXPLORE_ROWS}
    checks = []

    def check(claim, a, b, holds, se_a, se_b, k=1.0):
        checks.append({"claim": claim, "values": [a, b], "holds": None if None in (a, b) else holds(a, b),
                       "margin_se": margin_se(a, b, se_a, se_b, k)})

    order = ("ours_dense", "ours_sparse", "supervised_nav", "sptm", "random")
    for a, b in zip(order, order[1:]):
        check(f"SPL {LABELS[a]} > {LABELS[b]}", spl[a], spl[b], lambda x, y: x > y, spl_se[a], spl_se[b])
    check("SPL Ours-dense >= 2 x Random", spl["ours_dense"], spl["random"], lambda x, y: x >= 2 * y,
          spl_se["ours_dense"], spl_se["random"], 2.0)
    check("coverage Ours within 10% of the supervised topline", cov["ours_dense"], cov["supervised_explore"],
          lambda x, y: x >= 0.9 * y, cov_se["ours_dense"], cov_se["supervised_explore"], 0.9)
    check("coverage Ours > EC", cov["ours_dense"], cov["ec"], lambda x, y: x > y, cov_se["ours_dense"], cov_se["ec"])
    return checks


SEED_FIGURES = ("spl", "success", "coverage_m2")  # what the report keeps of each seed's own result


def merge_seeds(per_seed: list[dict]) -> dict:
    """One method's eval results of several training seeds (the same eval set) as one: SPL, success and coverage
    averaged over the seeds, every seed's goal records and coverage episodes in seed order (`n_seeds` says how to
    split them), and each seed's own figures under `seeds`. One seed: its result as it is."""
    if len(per_seed) == 1:
        return per_seed[0]
    out = dict(per_seed[0])
    for k in ("spl", "success", "coverage_m2"):
        out[k] = _mean(r.get(k) for r in per_seed)
    out["goals"] = [g for r in per_seed for g in r.get("goals") or []]
    out["coverage_m2_episodes"] = [c for r in per_seed for c in r.get("coverage_m2_episodes") or []]
    out["seeds"] = [{k: r.get(k) for k in SEED_FIGURES} for r in per_seed]
    out["n_seeds"] = len(per_seed)
    return out


def _per_seed(res: dict, items: list) -> list[list]:
    """A merged result's items (goals or coverage episodes), split back into one list per seed."""
    n = res.get("n_seeds", 1)
    k = len(items) // n if n else 0
    return [items[i * k:(i + 1) * k] for i in range(n)] if n > 1 else [items]


def _errors(results: dict, houses: list, rows, values) -> dict:
    """Per method: the standard error per house of values(result) (one list per seed: the error includes the
    seed-to-seed spread) and that of the mean over houses."""
    out = {}
    for m in rows:
        per = {h: seeded_standard_error(values(results[h][m])) if m in results[h] else None for h in houses}
        per["mean"] = (float(np.sqrt(sum(per[h] ** 2 for h in houses))) / len(houses)
                       if all(per[h] is not None for h in houses) else None)
        out[m] = per
    return out


def _goal_values(metric: str):
    def values(res):
        out = []
        for goals in _per_seed(res, res.get("goals") or []):
            s, l, d = goal_columns(goals)
            out.append([float(x) for x in s] if metric == "success" else list(spl_terms(s, l, d)))
        return out
    return values


def rnet_table(rnet: dict | None) -> dict:
    """{house: [per seed R figures]} -> {house: the means over seeds (and the seed count)}, plus "mean" over houses;
    `of_ceiling` is the temporal pair accuracy over the label ceiling."""
    out = {}
    for h, seeds in (rnet or {}).items():
        if seeds:
            row = {k: _mean(s.get(k) for s in seeds) for k in seeds[0]}
            row["of_ceiling"] = _mean(s["pair_accuracy"] / s["label_ceiling"] for s in seeds)
            out[h] = {**row, "seeds": len(seeds)}
    if out:
        keys = [k for k in next(iter(out.values())) if k != "seeds"]
        out["mean"] = {k: _mean(out[h][k] for h in list(out)) for k in keys}
    return out


def write_report(out: str, cfg: Config, results: dict, timings: dict | None = None,
                 graphs: dict | None = None, snapshots: dict | None = None, rnet: dict | None = None,
                 hosts: dict | None = None) -> dict:
    """results: {house: {method: eval result}}; timings: {house: {part: s}}; graphs: {house: `selfnav graph` means of
    ours}; snapshots: {house: [per seed {method: {update: {spl, success}}}]}, the learning curves' evaluations;
    rnet: {house: [per seed `rnet_quality` figures]}; hosts: {house: [`evaluation.hosts` records]}, the machines
    that worked on it (the last five optional)."""
    houses = list(results)
    table = {}
    for metric in ("spl", "success"):
        table[metric] = {m: {h: results[h].get(m, {}).get(metric) for h in houses} for m in NAV_ROWS}
        for m in NAV_ROWS:
            table[metric][m]["mean"] = _mean(table[metric][m][h] for h in houses)
    coverage = {m: {h: results[h].get(m, {}).get("coverage_m2") for h in houses} for m in EXPLORE_ROWS}
    for m in EXPLORE_ROWS:
        coverage[m]["mean"] = _mean(coverage[m][h] for h in houses)
    breakdown = {}
    for m in NAV_ROWS:
        goals = [g for h in houses for g in results[h].get(m, {}).get("goals", [])]
        breakdown[m] = goals
    curves = {m: _avg_curve(_curves(out, houses, m, "episode/coverage_m2")) for m in EXPLORE_ROWS if m != "random"}
    ablation = {"discrete (ours)": {"reward": _avg_curve(_curves(out, houses, "ours_dense", "reward/curiosity")),
                                    "coverage": curves.get("ours_dense", [])},
                "continuous (EC)": {"reward": _avg_curve(_curves(out, houses, "ec", "reward/ec")),
                                    "coverage": curves.get("ec", [])}}
    table_se = {metric: _errors(results, houses, NAV_ROWS, _goal_values(metric)) for metric in ("spl", "success")}
    coverage_se = _errors(results, houses, EXPLORE_ROWS,
                          lambda res: _per_seed(res, res.get("coverage_m2_episodes") or []))
    episodes = sorted({len(_per_seed(results[h][m], results[h][m].get("coverage_m2_episodes") or [])[0])
                       for h in houses for m in EXPLORE_ROWS if m in results[h]})
    seeds = {h: {m: res.get("seeds") or [{k: res.get(k) for k in SEED_FIGURES}]  # one seed so far: its own
                 for m, res in results[h].items()} for h in houses}
    n_seeds = max([1] + [results[h][m].get("n_seeds", 1) for h in houses for m in results[h]])
    st = cfg.stages
    report = {"preset": cfg.preset, "houses": houses, "explore_steps": st.nav_explore_steps, "nav_steps": st.nav_steps,
              "eval_goals": st.eval_goals, "coverage_episodes": episodes, "explore_updates": st.explore_updates,
              "navigate_updates": st.navigate_updates, "seeds": n_seeds, "per_seed": seeds, "table": table, "table_se": table_se,
              "coverage_m2": coverage, "coverage_se": coverage_se, "coverage_curves": curves,
              "curve_env_steps": _stage_steps(out, houses), "ablation": ablation,
              "checks": paper_checks(table, coverage, table_se, coverage_se),
              "memory_graph": graphs or {}, "timings_s": timings or {}, "per_goal": breakdown,
              "curve_goals": st.curve_goals, "nav_curves": nav_curves(out, houses, snapshots),
              "rnet": rnet_table(rnet), "hosts": hosts or {}}
    report["targets"] = scale_targets(table, coverage, table_se, coverage_se, report["rnet"], timings)
    atomic_write_text(os.path.join(out, "report.json"), json.dumps(report, indent=1))
    figs = _plots(out, report)
    atomic_write_text(os.path.join(out, "report.md"), _markdown(report, figs))
    return report


def _fmt(v, pct=True, se=None, digits=1):
    if v is None:
        return "—"
    k = 100 if pct else 1
    return f"{k * v:.{digits}f}" + ("" if se is None else f" ± {k * se:.{digits}f}")


def _markdown(r: dict, figs: list[str]) -> str:
    lines = [*_md_intro(r), *_md_navigation(r), *_md_coverage(r), *_md_claims(r)]
    if r.get("targets"):
        lines += ["", *targets_markdown(r["targets"])]
    lines += [*_md_rnet(r), *_md_memory_graph(r), *_md_time(r), *_md_hosts(r)]
    lines += [""] + [f"![{f}]({f})" for f in figs] + [""]
    return "\n".join(lines)


def _md_head(houses: list[str]) -> str:
    return "| | " + " | ".join(f"house {h}" for h in houses) + " | Mean |\n|---|" + "---|" * (len(houses) + 1)


def _md_intro(r: dict) -> list[str]:
    lines = [f"# selfnav reproduction report ({r['preset']} preset)", "",
             f"Houses {', '.join(r['houses'])}; {r['eval_goals']} eval goals per house; each navigation episode: "
             f"{r['explore_steps']} exploration steps then {r['nav_steps']} navigation steps (goal switching on "
             f"success within 1 m); {r['explore_updates']} exploration and {r['navigate_updates']} navigation PPO "
             f"updates per method; coverage is the mean of {'/'.join(map(str, r['coverage_episodes']))} exploration "
             f"episodes of {r['explore_steps']} steps from the entrance. ± is one standard error of the mean, over the "
             "goals (navigation) or the episodes (coverage); a house mean's error combines those of its houses.", ""]
    if r.get("seeds", 1) > 1:
        lines[-1:-1] = [f"Every learned method was trained with {r['seeds']} seeds, each evaluated on the same goals; a "
                        "cell is the mean over seeds, and its error adds the seed-to-seed spread to the goals' "
                        "(sqrt(SE_goals² + SE_seeds²)).", ""]
    return lines


def _md_navigation(r: dict) -> list[str]:
    houses, lines = r["houses"], []
    for metric, title in (("spl", "SPL (%)"), ("success", "Success rate (%)")):
        lines += [f"## {title}", "", _md_head(houses)]
        for m in NAV_ROWS:
            row, se = r["table"][metric][m], r["table_se"][metric][m]
            lines.append(f"| {LABELS[m]} | " + " | ".join(_fmt(row[k], True, se[k]) for k in [*houses, "mean"]) + " |")
        lines.append("")
    if r.get("seeds", 1) > 1:
        lines += ["## SPL (%) of each seed", "", "| | " + " | ".join(f"house {h}" for h in houses) + " |",
                  "|---|" + "---|" * len(houses)]
        for m in NAV_ROWS:
            cells = [" / ".join(_fmt(s["spl"]) for s in r["per_seed"][h].get(m, [])) or "—" for h in houses]
            lines.append(f"| {LABELS[m]} | " + " | ".join(cells) + " |")
        lines.append("")
    return lines


def _md_coverage(r: dict) -> list[str]:
    houses = r["houses"]
    lines = ["## Exploration coverage (m², after the exploration episode)", "", _md_head(houses)]
    for m in EXPLORE_ROWS:
        row, se = r["coverage_m2"][m], r["coverage_se"][m]
        lines.append(f"| {LABELS[m]} | " + " | ".join(_fmt(row[k], False, se[k]) for k in [*houses, "mean"]) + " |")
    return lines


def _md_claims(r: dict) -> list[str]:
    lines = ["", "## The paper's claims, checked on the means", "",
             "margin: the left side minus the right side (for a ratio claim, minus the ratio times it) in standard "
             "errors; within ±2 the data do not settle the claim either way.", "",
             "| claim | values | holds | margin (SE) |", "|---|---|---|---|"]
    for c in r["checks"]:
        vals = ", ".join("—" if v is None else f"{v:.3f}" for v in c["values"])
        margin = "—" if c.get("margin_se") is None else f"{c['margin_se']:+.1f}"
        lines.append(f"| {c['claim']} | {vals} | {'—' if c['holds'] is None else ('yes' if c['holds'] else 'no')} "
                     f"| {margin} |")
    return lines


def _md_rnet(r: dict) -> list[str]:
    if not r.get("rnet"):
        return []
    lines = ["", "## Stage 1: R on fresh random walks (`selfnav rnet eval`)", "",
             "Temporal pairs are labelled as R was trained (reachable within k steps, or at least gamma k apart); "
             "the label ceiling is the accuracy of an oracle that knows where each frame was taken (random walks "
             "revisit places, so no R reaches 100%). Geodesic pairs: within 1 m against at least 3 m apart.", "",
             "| house | seeds | temporal accuracy | label ceiling | of the ceiling | ROC AUC | geodesic accuracy | "
             "geodesic ROC AUC |", "|---|---|---|---|---|---|---|---|"]
    for h, q in r["rnet"].items():
        lines.append(f"| {h} | {q.get('seeds', '')} | {_fmt(q['pair_accuracy'])} % | {_fmt(q['label_ceiling'])} % | "
                     f"{_fmt(q['of_ceiling'])} % | {_fmt(q['roc_auc'], False, digits=3)} | "
                     f"{_fmt(q['geodesic_accuracy'])} % | {_fmt(q['geodesic_auc'], False, digits=3)} |")
    return lines


def _md_memory_graph(r: dict) -> list[str]:
    if not r.get("memory_graph"):
        return []
    lines = ["", f"## Ours' memory graph (the dense reward's distance), after {r['explore_steps']} exploration "
             "steps", "", "Measured by `selfnav graph`: SMB entries placed where they were seen; Spearman is the "
             "rank correlation of graph distance (edges) with geodesic distance (m) over connected entry pairs; "
             "localisation is the geodesic distance from the agent to its closest entry p_t.", "",
             "| house | SMB entries | edges | connected pairs | Spearman | m per edge | localisation (median m) | "
             "p_t over 3 m away |", "|---|---|---|---|---|---|---|---|"]
    for h, g in r["memory_graph"].items():
        lines.append(f"| {h} | {_fmt(g['entries'], False)} | {_fmt(g['edges'], False)} | {_fmt(g['connected'])} % | "
                     f"{_fmt(g['spearman'], False, digits=2)} | {_fmt(g['m_per_edge'], False, digits=2)} | "
                     f"{_fmt(g['localisation_m_median'], False, digits=2)} | {_fmt(g['localisation_far'])} % |")
    return lines


def _md_time(r: dict) -> list[str]:
    if not r["timings_s"]:
        return []
    lines = ["", "## Time (wall clock, seconds, as first measured; reused parts keep their time)", "",
             "| house | part | s |", "|---|---|---|"]
    for h, parts in r["timings_s"].items():
        for part, sec in parts.items():
            lines.append(f"| {h} | {part} | {sec:.0f} |")
        lines.append(f"| {h} | **total** | {sum(parts.values()):.0f} |")
    return lines


def _md_hosts(r: dict) -> list[str]:
    if not any(r["hosts"].values()):
        return []
    lines = ["", "## Hosts (each start of work on a house; g: R's encoder, forward and backward, one thread)", "",
             "| house | started | CPU | cores | torch | g frames/s |", "|---|---|---|---|---|---|"]
    for h, rows in r["hosts"].items():
        for row in rows:
            lines.append(f"| {h} | {row['started']} | {row['cpu']} | {row['cores']} | {row['torch_cpu']} | "
                         f"{row['g_frames_per_s']:.0f} |")
    return lines


def _smooth(xs: list[float], n: int = 5) -> list[float]:
    """Trailing mean over the last n values (fewer at the start)."""
    c = np.cumsum(np.concatenate([[0.0], np.asarray(xs, float)]))
    i = np.arange(1, len(xs) + 1)
    return list((c[i] - c[np.maximum(0, i - n)]) / np.minimum(i, n))


PLOT_INPUTS = ("per_goal", "coverage_curves", "curve_env_steps", "nav_curves", "curve_goals", "ablation")
PLOTS_DRAWN = "plots.json"  # the digest of what the figures in `out` were drawn from, and their names


def _plot_digest(r: dict) -> str:
    """What the figures depend on: the report's plotted fields and the code that draws them (this file, and the
    metrics module whose distance breakdown the first figure plots)."""
    h = hashlib.sha256()
    for path in (__file__, metrics.__file__):
        with open(path, "rb") as f:
            h.update(f.read() + b"\0")
    h.update(json.dumps({k: r.get(k) for k in PLOT_INPUTS}, sort_keys=True, default=str).encode())
    return h.hexdigest()


def _drawn_before(out: str, digest: str) -> list[str] | None:
    """The figures' names if `out` holds every one of them drawn from the same inputs, else None. A missing,
    unreadable or malformed record only means they are drawn again: it holds nothing the report cannot remake."""
    try:
        with open(os.path.join(out, PLOTS_DRAWN)) as f:
            rec = json.load(f)
        files = rec["files"]
        same = rec["digest"] == digest and isinstance(files, list) and \
            all(isinstance(n, str) and n == os.path.basename(n) for n in files)  # names in `out`, no paths
    except (OSError, ValueError, KeyError, TypeError):
        return None
    return list(files) if same and all(os.path.isfile(os.path.join(out, n)) for n in files) else None


def _plots(out: str, r: dict) -> list[str]:
    """Draw the report's figures into `out`; the names of the files written. Figures already there, drawn from the
    same inputs by the same code, are kept as they are (a report remade with nothing new redraws nothing)."""
    digest, record = _plot_digest(r), os.path.join(out, PLOTS_DRAWN)
    kept = _drawn_before(out, digest)
    if kept is not None:
        return kept
    if os.path.exists(record):
        os.remove(record)  # a redraw cut short leaves no record vouching for its files
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    files = []
    for draw in (_plot_by_distance, _plot_coverage, _plot_nav_curves, _plot_ablation):
        fig, name = draw(plt, r)
        if fig is None:
            continue
        fig.tight_layout()
        fig.savefig(os.path.join(out, name), dpi=110)
        plt.close(fig)
        files.append(name)
    atomic_write_text(record, json.dumps({"digest": digest, "files": files}))
    return files


def _update_axis(r: dict):
    """x values for n per-update points: thousands of exploration steps where every update's steps are known, else
    the update index; and the axis label."""
    steps = r.get("curve_env_steps") or []
    return lambda n: ([v / 1000 for v in steps[:n]], "exploration steps (thousands)") if len(steps) >= n else \
        (list(range(1, n + 1)), "PPO update")


def _legend(ax):
    """A legend where the axes have labelled lines (a report of a run with no curves yet has none)."""
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=7)


def _plot_by_distance(plt, r: dict):
    goals = r["per_goal"]
    fig, ax = plt.subplots(1, 3, figsize=(13, 3.6))
    ref = next((goals[m] for m in ("ours_dense", "random") if goals.get(m)), [])
    ax[0].hist([g["shortest_m"] for g in ref], bins=12, color="#777")
    ax[0].set(title="start-goal shortest distance", xlabel="m", ylabel="goals")
    for m in NAV_ROWS:
        if not goals.get(m):
            continue
        b = breakdown(*goal_columns(goals[m]))
        xs = [f"{int(x['from_m'])}-" + (f"{int(x['to_m'])}" if x["to_m"] else "") for x in b]
        ax[1].plot(xs, [np.nan if x["spl"] is None else x["spl"] for x in b], marker="o", label=LABELS[m])
        ax[2].plot(xs, [np.nan if x["success"] is None else x["success"] for x in b], marker="o", label=LABELS[m])
    ax[1].set(title="SPL by distance (m)", ylim=(0, 1))
    ax[2].set(title="success by distance (m)", ylim=(0, 1))
    _legend(ax[2])
    return fig, "navigation_by_distance.png"


def _plot_coverage(plt, r: dict):
    xs = _update_axis(r)
    fig, ax = plt.subplots(figsize=(5, 3.6))
    for m, c in r["coverage_curves"].items():
        if c:
            x, xlabel = xs(len(c))
            line, = ax.plot(x, c, alpha=0.25)
            ax.plot(x, _smooth(c), color=line.get_color(), label=LABELS[m])
            ax.set_xlabel(xlabel)
    ax.set(title="exploration coverage during training (faint: per update; line: mean of the last 5)",
           ylabel="coverage (m²)")
    ax.title.set_fontsize(8)
    _legend(ax)
    return fig, "coverage_curves.png"


def _plot_nav_curves(plt, r: dict):
    nc = r.get("nav_curves") or {}
    if not any(c["train_update"] for c in nc.values()):
        return None, None
    fig, ax = plt.subplots(1, 3, figsize=(14, 3.6))
    for m, c in nc.items():
        if c["update"]:
            ax[0].plot(c["update"], c["spl"], marker="o", label=LABELS[m])
        if c["train_update"]:
            line, = ax[1].plot(c["train_update"], c["true_arrivals"], alpha=0.25)
            ax[1].plot(c["train_update"], _smooth([np.nan if v is None else v for v in c["true_arrivals"]]),
                       color=line.get_color(), label=LABELS[m], marker=".")
            line, = ax[2].plot(c["train_update"], c["train_reward"], alpha=0.25)
            ax[2].plot(c["train_update"], _smooth(c["train_reward"]), color=line.get_color(), label=LABELS[m],
                       marker=".")
    ax[0].set(title=f"SPL on {r.get('curve_goals')} fixed goals, by snapshot", xlabel="navigation update",
              ylim=(0, 1))
    ax[1].set(title="true goal arrivals per training episode", xlabel="navigation update")
    ax[2].set(title="training reward per episode (each its own)", xlabel="navigation update")
    for a in ax:
        a.title.set_fontsize(9)
    _legend(ax[0])
    return fig, "navigation_curves.png"


def _plot_ablation(plt, r: dict):
    xs = _update_axis(r)
    fig, ax = plt.subplots(1, 2, figsize=(10, 3.6))
    for name, d in r["ablation"].items():
        for a, ys in ((ax[0], d["reward"]), (ax[1], d["coverage"])):
            if ys:
                x, xlabel = xs(len(ys))
                line, = a.plot(x, ys, alpha=0.25)
                a.plot(x, _smooth(ys), color=line.get_color(), label=name)
                a.set_xlabel(xlabel)
    ax[0].set(title="intrinsic reward per episode")
    ax[1].set(title="coverage (m²)")
    _legend(ax[1])
    return fig, "ablation_bonus.png"
