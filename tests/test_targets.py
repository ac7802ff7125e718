"""Issue 12's targets on a report's figures (`evaluation/targets.py`), worked by hand with friendly numbers."""

import pytest

from selfnav.evaluation.targets import scale_targets, seed_seconds, targets_markdown


def test_seed_seconds_by_part_name():
    parts = {"train ours_dense": 1000.0, "evaluate": 500.0, "eval memory graph": 20.0,
             "train ours_dense (seed 1)": 900.0, "evaluate (seed 1)": 400.0, "train sptm (seed 12)": 7.0}
    assert seed_seconds(parts) == {0: 1520.0, 1: 1300.0, 12: 7.0}


def _figures(sup=0.30, sparse=0.20, dense=0.25, rnd=0.10, ours_cov=27.0, top=30.0, ec=28.0):
    table = {"spl": {"supervised_nav": {"mean": sup}, "ours_sparse": {"mean": sparse}, "ours_dense": {"mean": dense},
                     "random": {"mean": rnd}}}
    se = {"spl": {m: {"mean": 0.01} for m in table["spl"]}}
    cov = {"ours_dense": {"mean": ours_cov}, "supervised_explore": {"mean": top}, "ec": {"mean": ec}}
    cse = {m: {"mean": 1.0} for m in cov}
    rnet = {"mean": {"of_ceiling": 0.96, "geodesic_auc": 0.95}}
    timings = {"7": {"train ours_dense": 3600.0, "train ours_dense (seed 1)": 9900.0}, "8": {"evaluate": 100.0}}
    return table, cov, se, cse, rnet, timings


def test_targets_hand_worked():
    rows = {r["target"]: r for r in scale_targets(*_figures())}
    sup = rows["SPL Supervised / Random"]
    assert sup["value"] == pytest.approx(3.0) and sup["holds"] and sup["short_by"] == 0.0
    assert sup["margin_se"] == pytest.approx((0.30 - 1.5 * 0.10) / (0.01 ** 2 + (1.5 * 0.01) ** 2) ** 0.5)
    assert rows["SPL Ours-sparse / Random"]["holds"]  # 2.0 >= 1.5
    dense_sparse = rows["SPL Ours-dense / Ours-sparse"]
    assert dense_sparse["value"] == pytest.approx(1.25) and dense_sparse["holds"]
    paper = rows["SPL Ours-dense / Random (the paper's claim)"]
    assert paper["value"] == pytest.approx(2.5) and paper["holds"]
    top = rows["coverage Ours / supervised topline"]
    assert top["value"] == pytest.approx(0.9) and top["holds"]  # 27 / 30 is exactly the goal
    ec = rows["coverage Ours / EC (above 1)"]
    assert not ec["holds"] and ec["short_by"] == pytest.approx(1 - 27 / 28)
    r = rows["R temporal accuracy / label ceiling"]
    assert not r["holds"] and r["short_by"] == pytest.approx(0.01)
    assert rows["R geodesic ROC AUC"]["holds"]  # 0.95 is the goal
    t = rows["hours per house and seed (the slowest; at most)"]
    assert t["value"] == pytest.approx(2.75) and not t["holds"] and t["short_by"] == pytest.approx(0.25)


def test_targets_that_miss_say_by_how_much():
    rows = {r["target"]: r for r in scale_targets(*_figures(sup=0.12, dense=0.15, sparse=0.20, ec=20.0))}
    assert rows["SPL Supervised / Random"]["short_by"] == pytest.approx(1.5 - 1.2)
    assert rows["SPL Ours-dense / Ours-sparse"]["short_by"] == pytest.approx(0.25)
    assert rows["SPL Ours-dense / Random (the paper's claim)"]["short_by"] == pytest.approx(0.5)
    assert rows["coverage Ours / EC (above 1)"]["holds"]
    md = "\n".join(targets_markdown(list(rows.values())))
    assert "| SPL Supervised / Random | 1.20x | >= 1.5x | no | 0.30x |" in md
    assert "| hours per house and seed (the slowest; at most) | 2.75h | <= 2.5h | no | 0.25h | — |" in md


def test_missing_figures_are_neither_held_nor_missed():
    table, cov, se, cse, _, _ = _figures()
    table["spl"]["random"]["mean"] = None
    rows = {r["target"]: r for r in scale_targets(table, cov, se, cse, {}, {})}
    assert rows["SPL Supervised / Random"]["holds"] is None and rows["R geodesic ROC AUC"]["value"] is None
    assert rows["hours per house and seed (the slowest; at most)"]["holds"] is None


def test_a_near_miss_never_prints_as_its_goal():
    """R at 0.967 of the ceiling misses 0.97: two decimals would print it as 0.97x, short by 0.00x."""
    table, cov, se, cse, _, timings = _figures()
    rnet = {"mean": {"of_ceiling": 0.967, "geodesic_auc": 0.9499}}
    rows = {r["target"]: r for r in scale_targets(table, cov, se, cse, rnet, timings)}
    md = "\n".join(targets_markdown(list(rows.values())))
    assert "| R temporal accuracy / label ceiling | 0.967x | >= 0.97x | no | 0.003x | — |" in md
    assert "| R geodesic ROC AUC | 0.9499 | >= 0.95 | no | 0.0001 | — |" in md
    assert "| SPL Supervised / Random | 3.00x | >= 1.5x | yes | 0.00x |" in md  # met: two decimals
