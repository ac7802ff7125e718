import glob
import json
import os
import shutil
import time

import numpy as np
import pytest

from selfnav.evaluation.report import EXPLORE_ROWS, NAV_ROWS
from selfnav.runtime.reproduce import METHODS, REFERENCE_METHODS, StaleRunError, reproduce


def test_reproduce_tiny_writes_a_complete_report(tmp_path):
    out = str(tmp_path)
    t0 = time.monotonic()
    rep = reproduce("tiny", ["1"], out, mode="debug", actors=1, quiet=True)
    wall = time.monotonic() - t0
    for metric in ("spl", "success"):
        assert set(rep["table"][metric]) == set(NAV_ROWS)
        for m in NAV_ROWS:
            assert rep["table"][metric][m]["1"] is not None and rep["table"][metric][m]["mean"] is not None
    assert all(rep["coverage_m2"][m]["1"] > 0 for m in EXPLORE_ROWS)
    assert all(rep["coverage_curves"][m] for m in EXPLORE_ROWS if m != "random")
    # the claims are checked on the report's own means: values and verdicts recomputed here from the table
    spl = {m: rep["table"]["spl"][m]["mean"] for m in NAV_ROWS}
    cov = {m: rep["coverage_m2"][m]["mean"] for m in EXPLORE_ROWS}
    order = ["ours_dense", "ours_sparse", "supervised_nav", "sptm", "random"]
    want = [([spl[a], spl[b]], spl[a] > spl[b]) for a, b in zip(order, order[1:])]
    want += [([spl["ours_dense"], spl["random"]], spl["ours_dense"] >= 2 * spl["random"]),
             ([cov["ours_dense"], cov["supervised_explore"]], cov["ours_dense"] >= 0.9 * cov["supervised_explore"]),
             ([cov["ours_dense"], cov["ec"]], cov["ours_dense"] > cov["ec"])]
    assert [(c["values"], c["holds"]) for c in rep["checks"]] == want
    # standard errors over the 3 goals and the coverage episodes, and each claim's margin in them
    assert all(rep["table_se"][k][m]["1"] is not None for k in ("spl", "success") for m in NAV_ROWS)
    assert all(rep["coverage_se"][m]["1"] is not None for m in EXPLORE_ROWS)
    assert rep["coverage_episodes"] == [2]
    parts = rep["timings_s"]["1"]
    (host,) = rep["hosts"]["1"]  # the machine that worked on the house, and its speed
    assert host["g_frames_per_s"] > 0 and f"| 1 | {host['started']} |" in open(os.path.join(out, "report.md")).read()
    assert {"train ours_dense", "train sptm", "evaluate", "eval memory graph"} <= set(parts)
    g = rep["memory_graph"]["1"]
    assert g["entries"] >= 1 and {"edges", "connected", "spearman", "localisation_m_median"} <= set(g)
    assert all(v > 0 for v in parts.values()) and sum(parts.values()) <= wall  # the parts ran one after another
    md = open(os.path.join(out, "report.md")).read()
    for label in ("Random", "SPTM", "Supervised", "Ours-sparse", "Ours-dense", "EC", "No memory", "claims", "total",
                  "memory graph", "Explorer, goal ignored", "Ours-dense, wrong goals"):
        assert label in md
    # the reference row: ours_dense's policies, each goal shown another goal's view
    wrong = json.load(open(os.path.join(out, "house_1", "wrong_goals", "eval.json")))
    assert wrong["wrong_goals"] is True and wrong["n_goals"] == 3
    assert not json.load(open(os.path.join(out, "house_1", "ours_dense", "eval.json")))["wrong_goals"]
    # learning curves: each navigation method's snapshots (before and after its one update) on 2 fixed goals
    for m in ("ours_dense", "ours_sparse", "supervised_nav"):
        c = rep["nav_curves"][m]
        assert c["update"] == [0, 1] and all(0 <= v <= 1 for v in c["spl"]) and c["train_update"] == [1]
        assert os.path.exists(os.path.join(out, "house_1", m, "curve.json"))
    for png in ("navigation_by_distance.png", "coverage_curves.png", "ablation_bonus.png", "navigation_curves.png"):
        assert os.path.getsize(os.path.join(out, png)) > 1000
    assert json.load(open(os.path.join(out, "report.json")))["preset"] == "tiny"
    q = rep["rnet"]["1"]  # stage 1's R measured on fresh walks, cached beside ours
    saved = json.load(open(os.path.join(out, "house_1", "ours_dense", "rnet_eval.json")))
    assert q["pair_accuracy"] == saved["temporal"]["pair_accuracy"] and q["seeds"] == 1
    assert q["of_ceiling"] == pytest.approx(q["pair_accuracy"] / saved["temporal"]["label_ceiling"]["pair_accuracy"])
    assert "Stage 1: R on fresh random walks" in md
    targets = {t["target"]: t for t in rep["targets"]}  # issue 12's targets, on the report's own figures
    assert targets["R geodesic ROC AUC"]["value"] == q["geodesic_auc"]
    paper = targets["SPL Ours-dense / Random (the paper's claim)"]["value"]
    assert paper == (pytest.approx(spl["ours_dense"] / spl["random"]) if spl["random"] else None)
    assert "## Targets at the cpu scale (issue 12)" in md
    for m in METHODS:
        assert os.path.exists(os.path.join(out, "house_1", m, "checkpoints", "final.pt"))
    # a second run reuses everything: same numbers, no training
    before = os.path.getmtime(os.path.join(out, "house_1", "ours_dense", "checkpoints", "final.pt"))
    again = reproduce("tiny", ["1"], out, mode="debug", actors=1, quiet=True)
    assert again["table"] == rep["table"]
    assert os.path.getmtime(os.path.join(out, "house_1", "ours_dense", "checkpoints", "final.pt")) == before
    # --report-only: the report of what is finished (seed 0 of house 1; house 5 and seed 1 not started), nothing run
    so_far = reproduce("tiny", ["1", "5"], out, quiet=True, seeds=2, report_only=True)
    assert so_far["table"] == rep["table"] and so_far["seeds"] == 1 and so_far["nav_curves"] == rep["nav_curves"]
    assert so_far["memory_graph"] == rep["memory_graph"] and so_far["rnet"] == rep["rnet"]
    assert not os.path.exists(os.path.join(out, "house_1", "seed_1")) and not os.path.exists(os.path.join(out, "house_5"))
    with pytest.raises(FileNotFoundError, match="no such folder"):
        reproduce("tiny", ["1"], str(tmp_path / "empty"), quiet=True, report_only=True)
    os.makedirs(tmp_path / "empty")
    with pytest.raises(FileNotFoundError, match="no house has a seed with every method evaluated yet"):
        reproduce("tiny", ["1"], str(tmp_path / "empty"), quiet=True, report_only=True)
    # another config on the same --out is refused, naming what differs, before anything is trained or overwritten
    with pytest.raises(StaleRunError, match=r"stages\.explore_updates: run has 1, this command 2"):
        reproduce("tiny", ["1"], out, mode="debug", actors=1, quiet=True, overrides=["stages.explore_updates=2"])
    with pytest.raises(StaleRunError, match="has 3 goals"):
        reproduce("tiny", ["1"], out, mode="debug", actors=1, quiet=True, overrides=["stages.eval_goals=4"])
    assert os.path.getmtime(os.path.join(out, "house_1", "ours_dense", "checkpoints", "final.pt")) == before
    assert json.load(open(os.path.join(out, "report.json")))["table"] == rep["table"]
    # --seeds 2: seed 0 reused, seed 1 trained beside it; each cell the mean of the seeds, on the same eval set
    two = reproduce("tiny", ["1"], out, mode="debug", actors=1, quiet=True, seeds=2)
    assert os.path.getmtime(os.path.join(out, "house_1", "ours_dense", "checkpoints", "final.pt")) == before
    for m in METHODS:
        assert os.path.exists(os.path.join(out, "house_1", "seed_1", m, "checkpoints", "final.pt"))
    assert two["seeds"] == 2
    seed1 = json.load(open(os.path.join(out, "house_1", "seed_1", "ours_dense", "eval.json")))
    assert two["table"]["spl"]["ours_dense"]["1"] == pytest.approx((rep["table"]["spl"]["ours_dense"]["1"] +
                                                                     seed1["spl"]) / 2)
    assert [s["spl"] for s in two["per_seed"]["1"]["ours_dense"]] == [rep["table"]["spl"]["ours_dense"]["1"],
                                                                      seed1["spl"]]
    assert "train ours_dense (seed 1)" in two["timings_s"]["1"] and two["rnet"]["1"]["seeds"] == 2
    assert len(two["hosts"]["1"]) == 2 and two["hosts"]["1"][0] == host  # a second start of work on the house
    assert "SPL (%) of each seed" in open(os.path.join(out, "report.md")).read()
    # the archive: each finished seed's small results kept, and a fresh --out goes on from them with no training
    arch, fresh = str(tmp_path / "archive"), str(tmp_path / "fresh")
    kept = reproduce("tiny", ["1"], out, mode="debug", actors=1, quiet=True, seeds=2, archive=arch)
    assert kept["table"] == two["table"]
    assert not [p for p in glob.glob(os.path.join(arch, "**", "*"), recursive=True) if p.endswith(".pt")]
    back = reproduce("tiny", ["1"], fresh, mode="debug", actors=1, quiet=True, seeds=2, archive=arch)
    assert not glob.glob(os.path.join(fresh, "**", "*.pt"), recursive=True)  # nothing trained again
    assert back["table"] == two["table"] and back["nav_curves"] == two["nav_curves"] and back["rnet"] == two["rnet"]
    assert back["memory_graph"] == two["memory_graph"] and back["coverage_curves"] == two["coverage_curves"]
    assert back["timings_s"] == two["timings_s"]
    assert kept["hosts"] == back["hosts"] == two["hosts"]  # nothing ran, so no machine added; the archive keeps them
    assert reproduce("tiny", ["1"], arch, quiet=True, seeds=2, report_only=True)["table"] == two["table"]
    # the same command with another config is refused on the archive's seeds too
    with pytest.raises(StaleRunError, match="stages.explore_updates"):
        reproduce("tiny", ["1"], str(tmp_path / "fresh2"), mode="debug", actors=1, quiet=True, seeds=2,
                  archive=arch, overrides=["stages.explore_updates=2"])
    # evaluations in 2 worker processes give the numbers of one after another: seed 1's navigation evaluations of
    # each kind (a policy, a reference row, Random), a coverage-only one and one method's 2 curve snapshots, redone
    # (6 jobs: redoing all 32 of both seeds, as the test once did, checks the same with 5.3x the jobs)
    redo = str(tmp_path / "redo")
    shutil.copytree(out, redo)
    gone = [os.path.join(redo, "house_1", "seed_1", m, "eval.json") for m in ("ours_dense", "wrong_goals", "random",
                                                                               "ec")]
    gone.append(os.path.join(redo, "house_1", "seed_1", "ours_sparse", "curve.json"))
    for p in gone:
        os.remove(p)  # each is there: a missing one fails here
    par = reproduce("tiny", ["1"], redo, mode="debug", actors=1, quiet=True, seeds=2, eval_workers=2)
    assert par["table"] == two["table"] and par["nav_curves"] == two["nav_curves"]
    assert par["coverage_m2"] == two["coverage_m2"] and par["per_goal"] == two["per_goal"]


def test_paper_checks_hand_made():
    from selfnav.evaluation.report import paper_checks

    spl = {"ours_dense": 0.5, "ours_sparse": 0.4, "supervised_nav": 0.45, "sptm": 0.2, "random": 0.1}
    table = {"spl": {m: {"mean": v} for m, v in spl.items()}}
    cov = {"random": 10.0, "ec": 20.0, "no_memory": 18.0, "ours_dense": 27.0, "supervised_explore": 30.0}
    checks = {c["claim"]: c["holds"] for c in paper_checks(table, {m: {"mean": v} for m, v in cov.items()})}
    assert checks["SPL Ours-dense > Ours-sparse"] is True
    assert checks["SPL Ours-sparse > Supervised"] is False
    assert checks["SPL Ours-dense >= 2 x Random"] is True
    assert checks["coverage Ours within 10% of the supervised topline"] is True  # 27 >= 0.9 * 30
    assert checks["coverage Ours > EC"] is True
    table["spl"]["sptm"]["mean"] = None
    checks = {c["claim"]: c["holds"] for c in paper_checks(table, {m: {"mean": v} for m, v in cov.items()})}
    assert checks["SPL SPTM > Random"] is None


def test_paper_checks_margins_in_standard_errors():
    from selfnav.evaluation.report import paper_checks

    spl = {"ours_dense": 0.5, "ours_sparse": 0.4, "supervised_nav": 0.45, "sptm": 0.2, "random": 0.1}
    table = {"spl": {m: {"mean": v} for m, v in spl.items()}}
    cov = {m: {"mean": v} for m, v in
           {"random": 10.0, "ec": 20.0, "no_memory": 18.0, "ours_dense": 27.0, "supervised_explore": 31.0}.items()}
    se = {"spl": {m: {"mean": 0.05} for m in spl}}
    cov_se = {m: {"mean": 1.0} for m in cov}
    c = {c["claim"]: c["margin_se"] for c in paper_checks(table, cov, se, cov_se)}
    assert c["SPL Ours-dense > Ours-sparse"] == pytest.approx(0.1 / np.hypot(0.05, 0.05))
    assert c["SPL Ours-sparse > Supervised"] == pytest.approx(-0.05 / np.hypot(0.05, 0.05))
    assert c["SPL Ours-dense >= 2 x Random"] == pytest.approx(0.3 / np.hypot(0.05, 0.1))
    assert c["coverage Ours within 10% of the supervised topline"] == pytest.approx((27 - 27.9) / np.hypot(1, 0.9))
    assert c["coverage Ours > EC"] == pytest.approx(7 / np.hypot(1, 1))
    assert all(c["margin_se"] is None for c in paper_checks(table, cov))  # no errors, no margins


def test_part_timer_counts_the_time_of_an_interrupted_part_when_it_is_resumed(tmp_path):
    import subprocess
    import sys
    import time

    from selfnav.evaluation.timing import PartTimer

    path = str(tmp_path / "timings.json")
    # a process killed with -9 in the middle of a part: only the heartbeat file knows how long it ran
    code = ("import time; from selfnav.evaluation.timing import PartTimer\n"
            f"t = PartTimer({path!r}, beat_s=0.05)\n"
            "with t('train x'):\n    time.sleep(60)\n")
    proc = subprocess.Popen([sys.executable, "-c", code])
    deadline = time.time() + 120
    partial = str(tmp_path / "timings.partial.json")
    while time.time() < deadline and not (os.path.exists(partial) and json.load(open(partial)).get("train x", 0) >= 0.5):
        assert proc.poll() is None, "the timed child exited early"
        time.sleep(0.05)
    proc.kill()
    proc.wait(10)
    assert os.path.exists(partial), "no heartbeat within the deadline"
    spent = json.load(open(partial))["train x"]
    assert spent >= 0.5 and not os.path.exists(path)
    t = PartTimer(path, beat_s=0.05)
    with t("train x"):  # the resumed run
        time.sleep(0.2)
    assert t.parts["train x"] >= spent + 0.2 and json.load(open(path)) == t.parts
    assert "train x" not in json.load(open(partial))
    with pytest.raises(KeyboardInterrupt):  # an interruption that Python sees is kept too
        with t("eval y"):
            raise KeyboardInterrupt
    assert "eval y" in json.load(open(partial)) and "eval y" not in json.load(open(path))
    first = t.parts["train x"]
    with PartTimer(path, beat_s=0.05)("train x"):  # a finished part run again (an evaluation added later) adds to it
        time.sleep(0.2)
    assert json.load(open(path))["train x"] >= first + 0.2


def test_part_timer_started_afresh_drops_the_seconds_of_an_attempt_that_left_nothing(tmp_path):
    from selfnav.evaluation.timing import PartTimer

    path = str(tmp_path / "timings.json")
    # an attempt interrupted after 1000 s whose run folder was then removed (or never checkpointed)
    (tmp_path / "timings.partial.json").write_text('{"train x": 1000.0, "train y": 7.0}')
    t = PartTimer(path, beat_s=60)
    with t("train x", fresh=True):
        pass
    assert t.parts["train x"] < 100, "the discarded attempt's 1000 s were counted"
    with t("train y"):  # resumed: its earlier seconds count
        pass
    assert t.parts["train y"] >= 7.0
    assert json.load(open(tmp_path / "timings.partial.json")) == {}


def test_corrupt_timings_file_is_named(tmp_path):
    from selfnav.evaluation.timing import PartTimer

    (tmp_path / "timings.json").write_text('{"train x": ')
    with pytest.raises(ValueError, match="timings.json: not a timings file"):
        PartTimer(str(tmp_path / "timings.json"))
    (tmp_path / "timings.json").write_text('["train x"]')
    with pytest.raises(ValueError, match="expected an object of seconds"):
        PartTimer(str(tmp_path / "timings.json"))


def test_seeded_standard_error_hand_worked():
    from selfnav.evaluation.metrics import seeded_standard_error, standard_error

    # two seeds on the same two goals: goal means 0.5, 1 -> SE_goals 0.25; seed means 0.5, 1 -> SE_seeds 0.25
    assert seeded_standard_error([[0.0, 1.0], [1.0, 1.0]]) == pytest.approx(np.hypot(0.25, 0.25))
    # one seed: the goals' error alone
    assert seeded_standard_error([[0.0, 1.0, 1.0]]) == pytest.approx(standard_error([0.0, 1.0, 1.0]))
    # seeds that agree on every goal add nothing to the goals' error
    assert seeded_standard_error([[0.0, 1.0], [0.0, 1.0]]) == pytest.approx(0.5)


def test_a_training_stopped_by_ctrl_c_or_sigterm_stops_the_reproduction(tmp_path, monkeypatch):
    """launch returns EXIT_STOPPED when its run was stopped: reproduce must stop too (it used to go on to the next
    part, or fail with 'training exited with None' when the learner had to be killed)."""
    import selfnav.runtime.reproduce as rp
    from selfnav.agent.config import preset
    from selfnav.runtime.runs import EXIT_STOPPED

    calls = []
    monkeypatch.setattr(rp, "launch", lambda *a, **k: calls.append(a) or EXIT_STOPPED)
    with pytest.raises(KeyboardInterrupt):
        rp._train("ours_dense", preset("tiny"), "tiny", 1, str(tmp_path), str(tmp_path / "ours_dense"), "zenoh", 1,
                  [], lambda s: None)
    assert len(calls) == 1
    monkeypatch.setattr(rp, "launch", lambda *a, **k: 3)
    with pytest.raises(RuntimeError, match="training exited with 3"):
        rp._train("ours_dense", preset("tiny"), "tiny", 1, str(tmp_path), str(tmp_path / "ours_dense"), "zenoh", 1,
                  [], lambda s: None)


def test_reproduce_set_reaches_the_training_processes_it_launches(tmp_path, monkeypatch):
    """`reproduce --set X=V` in zenoh mode: the learner and actors it launches parse their arguments to a config
    holding V, and the method's own overrides too (the overrides used to be passed bare, without --set, so every
    training exited with a usage error)."""
    import selfnav.runtime.reproduce as rp
    from selfnav.agent.config import preset
    from selfnav.cli import build_parser
    from selfnav.cli.common import config_of

    calls = []
    monkeypatch.setattr(rp, "launch", lambda args, *a, **k: calls.append(args) or 0)
    rp._train("ours_sparse", preset("tiny"), "tiny", 1, str(tmp_path), str(tmp_path / "ours_sparse"), "zenoh", 1,
              ["ppo.navigate_gamma=0.95", "rnet.epochs=2"], lambda s: None)
    a = build_parser().parse_args(["learner", *calls[0], "--out", str(tmp_path / "ours_sparse"), "--run", "r"])
    cfg = config_of(a)
    assert cfg.ppo.navigate_gamma == 0.95 and cfg.rnet.epochs == 2
    assert list(cfg.stages.navigate_rewards) == rp.METHODS["ours_sparse"][0]["stages.navigate_rewards"]


def test_rnet_table_means_over_seeds_and_houses_by_hand():
    from selfnav.evaluation.report import rnet_table

    def q(acc, ceil, auc):
        return {"pair_accuracy": acc, "label_ceiling": ceil, "roc_auc": auc, "geodesic_accuracy": None,
                "geodesic_auc": auc}

    t = rnet_table({"3": [q(0.8, 0.9, 0.90), q(0.9, 0.9, 0.94)], "4": [q(0.85, 0.85, 0.96)], "5": []})
    assert set(t) == {"3", "4", "mean"}
    assert t["3"]["pair_accuracy"] == pytest.approx(0.85) and t["3"]["seeds"] == 2
    assert t["3"]["of_ceiling"] == pytest.approx((0.8 / 0.9 + 1.0) / 2)  # each seed against its own ceiling
    assert t["3"]["geodesic_accuracy"] is None
    assert t["mean"]["of_ceiling"] == pytest.approx(((0.8 / 0.9 + 1.0) / 2 + 1.0) / 2)
    assert t["mean"]["roc_auc"] == pytest.approx((0.92 + 0.96) / 2)
    assert rnet_table(None) == {}


def test_a_reference_row_some_seeds_lack_is_left_out_and_said():
    """goal_blind is evaluated wherever ours_dense's checkpoint is; a seed restored from an archive without it still
    counts as finished, and the house's report then leaves the row out rather than average some seeds of it."""
    from selfnav.runtime.reproduce import merge_house

    def res(spl):
        return {"spl": spl, "success": spl, "coverage_m2": 1.0, "goals": [], "coverage_m2_episodes": []}

    logs = []
    two = merge_house([{"random": res(0.1), "goal_blind": res(0.2)}, {"random": res(0.3)}], logs.append, 7)
    assert set(two) == {"random"} and two["random"]["spl"] == pytest.approx(0.2)
    assert logs == ["house 7: goal_blind evaluated for 1 of 2 seeds; left out of the report"]
    assert set(merge_house([{"random": res(0.1)}, {"random": res(0.3), "goal_blind": res(0.2)}], logs.append, 7)) \
        == {"random"} and len(logs) == 2  # whichever seed lacks it
    both = merge_house([{"random": res(0.1), "goal_blind": res(0.2)}, {"random": res(0.3), "goal_blind": res(0.4)}],
                       logs.append, 7)
    assert both["goal_blind"]["spl"] == pytest.approx(0.3) and both["goal_blind"]["n_seeds"] == 2


def test_the_per_seed_table_shows_a_house_that_has_one_seed_so_far(tmp_path):
    """A reproduction under way: house 9 has three seeds and house 10 one; house 10's cell is its one seed's SPL, not
    a dash."""
    from selfnav.agent.config import preset
    from selfnav.evaluation.report import EXPLORE_ROWS, NAV_ROWS, merge_seeds, write_report

    def result(spl_value, reached):  # 4 goals, the first `reached` of them reached on their shortest path
        goals = [{"goal": i, "success": i < reached, "shortest_m": 2.0, "walked_m": 2.0} for i in range(4)]
        return {"spl": spl_value, "success": reached / 4, "coverage_m2": 20.0, "coverage_m2_episodes": [19.0, 21.0],
                "goals": goals}

    methods = sorted(set(NAV_ROWS) | set(EXPLORE_ROWS))
    results = {"9": {m: merge_seeds([result(0.1, 1), result(0.2, 2), result(0.3, 3)]) for m in methods},
               "10": {m: result(0.25, 2) for m in methods}}
    rep = write_report(str(tmp_path), preset("tiny"), results)
    assert [s["spl"] for s in rep["per_seed"]["10"]["ours_dense"]] == [0.25]
    md = open(tmp_path / "report.md").read()
    table = md.split("## SPL (%) of each seed")[1].split("##")[0]
    assert "| Ours-dense | 10.0 / 20.0 / 30.0 | 25.0 |" in table and "—" not in table


def test_a_report_remade_from_the_same_results_keeps_its_figures_and_redraws_them_when_anything_plotted_changes(
        tmp_path):
    from selfnav.agent.config import preset
    from selfnav.evaluation.report import EXPLORE_ROWS, NAV_ROWS, PLOTS_DRAWN, write_report

    def results(walked_m):
        goals = [{"goal": i, "success": i < 2, "shortest_m": 2.0 + i, "walked_m": walked_m} for i in range(4)]
        res = {"spl": 0.2, "success": 0.5, "coverage_m2": 20.0, "coverage_m2_episodes": [19.0, 21.0], "goals": goals}
        return {"1": {m: dict(res) for m in set(NAV_ROWS) | set(EXPLORE_ROWS)}}

    out, cfg = str(tmp_path), preset("tiny")
    write_report(out, cfg, results(3.0))
    pngs = sorted(p for p in os.listdir(out) if p.endswith(".png"))
    assert pngs and sorted(json.load(open(tmp_path / PLOTS_DRAWN))["files"]) == pngs
    stamp = {p: os.stat(tmp_path / p).st_mtime_ns for p in pngs}

    def redrawn():
        return sorted(p for p in pngs if os.stat(tmp_path / p).st_mtime_ns != stamp[p])

    def touch_all():
        for p in pngs:
            os.utime(tmp_path / p, ns=(1, 1))
            stamp[p] = 1

    write_report(out, cfg, results(3.0), timings={"1": {"evaluate": 5.0}})  # nothing plotted changed
    assert redrawn() == [] and all(f"![{p}]({p})" in (tmp_path / "report.md").read_text() for p in pngs)
    write_report(out, cfg, results(4.0))  # a goal's walked distance: the distance plot's SPL moves
    assert redrawn() == pngs  # every figure, from one record of what they were drawn from
    touch_all()
    os.remove(tmp_path / "coverage_curves.png")
    write_report(out, cfg, results(4.0))  # one figure gone: drawn again
    assert os.path.getsize(tmp_path / "coverage_curves.png") > 1000
    touch_all()
    (tmp_path / PLOTS_DRAWN).write_text('{"digest": ')  # a record cut short: redrawn, not an error
    write_report(out, cfg, results(4.0))
    assert redrawn() == pngs and json.load(open(tmp_path / PLOTS_DRAWN))["files"]
    touch_all()
    rec = json.load(open(tmp_path / PLOTS_DRAWN))
    (tmp_path / PLOTS_DRAWN).write_text(json.dumps({"digest": rec["digest"], "files": {p: 1 for p in pngs}}))
    write_report(out, cfg, results(4.0))  # the right digest, but its names not a list: malformed, so redrawn
    assert redrawn() == pngs and isinstance(json.load(open(tmp_path / PLOTS_DRAWN))["files"], list)
    touch_all()
    rec = json.load(open(tmp_path / PLOTS_DRAWN))
    paths = [str(tmp_path / p) for p in pngs]
    (tmp_path / PLOTS_DRAWN).write_text(json.dumps({"digest": rec["digest"], "files": paths}))
    write_report(out, cfg, results(4.0))  # names that are paths, even to the right files: malformed, so redrawn
    assert redrawn() == pngs and "](/" not in (tmp_path / "report.md").read_text()


def test_training_a_method_afresh_does_not_count_a_removed_attempt_and_a_resumed_one_does(tmp_path, monkeypatch):
    from selfnav.agent.config import preset
    from selfnav.evaluation.timing import PartTimer
    from selfnav.runtime import reproduce

    monkeypatch.setattr(reproduce, "_train", lambda *a, **k: None)  # the training itself is not what is checked
    folder = str(tmp_path)
    partial = tmp_path / "timings.partial.json"  # two interrupted attempts
    partial.write_text('{"train ours_sparse (seed 2)": 900.0, "train ec (seed 2)": 50.0}')
    timer = PartTimer(str(tmp_path / "timings.json"), beat_s=60)
    os.makedirs(tmp_path / "ec" / "checkpoints")
    (tmp_path / "ec" / "checkpoints" / "latest.pt").write_bytes(b"")  # ec's attempt left a checkpoint to go on from
    for name in ("ours_sparse", "ec"):
        reproduce.train_method(name, preset("tiny"), "tiny", 0, folder, "debug", 1, [], lambda m: None, timer, seed=2)
    assert timer.parts["train ours_sparse (seed 2)"] < 100 and timer.parts["train ec (seed 2)"] >= 50.0
    assert json.load(open(partial)) == {}
