import json
import os

from evaluation.reproduce import METHODS, reproduce
from evaluation.report import EXPLORE_ROWS, NAV_ROWS


def test_reproduce_tiny_writes_a_complete_report(tmp_path):
    out = str(tmp_path)
    rep = reproduce("tiny", ["1"], out, mode="debug", actors=1, quiet=True)
    for metric in ("spl", "success"):
        assert set(rep["table"][metric]) == set(NAV_ROWS)
        for m in NAV_ROWS:
            assert rep["table"][metric][m]["1"] is not None and rep["table"][metric][m]["mean"] is not None
    assert all(rep["coverage_m2"][m]["1"] > 0 for m in EXPLORE_ROWS)
    assert all(rep["coverage_curves"][m] for m in EXPLORE_ROWS)
    md = open(os.path.join(out, "report.md")).read()
    for label in ("Random", "SPTM", "Supervised", "Ours-sparse", "Ours-dense", "EC", "No memory"):
        assert label in md
    for png in ("navigation_by_distance.png", "coverage_curves.png", "ablation_bonus.png"):
        assert os.path.getsize(os.path.join(out, png)) > 1000
    assert json.load(open(os.path.join(out, "report.json")))["preset"] == "tiny"
    for m in METHODS:
        assert os.path.exists(os.path.join(out, "house_1", m, "checkpoints", "final.pt"))
    # a second run reuses everything: same numbers, no training
    before = os.path.getmtime(os.path.join(out, "house_1", "ours_dense", "checkpoints", "final.pt"))
    again = reproduce("tiny", ["1"], out, mode="debug", actors=1, quiet=True)
    assert again["table"] == rep["table"]
    assert os.path.getmtime(os.path.join(out, "house_1", "ours_dense", "checkpoints", "final.pt")) == before
