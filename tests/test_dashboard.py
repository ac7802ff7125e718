"""What the dashboards show: the live stream and the recordings of a tiny run hold the entity paths the layout
(dashboards.blueprint) reads, `rerun rrd verify` accepts every file, evaluation recordings hold every goal, the
summary at the end of `train` states what the run reached, and `--dashboard` serves a viewer on 127.0.0.1."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
import urllib.request

import pytest

from selfnav.agent.config import apply_overrides, preset
from selfnav.runtime.runs import run_debug
from selfnav.runtime.summary import format_summary, run_summary

RERUN = os.path.join(os.path.dirname(sys.executable), "rerun")


def _verify(path: str) -> None:
    r = subprocess.run([RERUN, "rrd", "verify", path], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stdout + r.stderr


def _entities(path: str) -> set[str]:
    r = subprocess.run([RERUN, "rrd", "print", path], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr[-2000:]
    return set(re.findall(r"rows \([^)]*\) - (/\S+)", r.stdout))


@pytest.fixture(scope="module")
def live_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("live")
    cfg = apply_overrides(preset("tiny"), ["stages.explore_updates=2", "stages.navigate_updates=2"])
    rrd = str(out / "live.rrd")
    run_debug(cfg, 1, str(out / "run"), n_actors=2, progress=False, quiet=True, rerun=rrd)
    return str(out / "run"), rrd


def test_the_live_stream_holds_what_the_layout_shows(live_run):
    run, rrd = live_run
    _verify(rrd)
    paths = _entities(rrd)
    for p in ("/map/walls", "/map/navigable", "/map/path", "/map/agent", "/map/smb", "/agent/view", "/events",
              "/training/rnet/rnet/train_accuracy", "/training/explore/reward/curiosity",
              "/training/explore/episode/coverage_m2", "/training/explore/episode/memory_size",
              "/training/explore/losses/approx_kl", "/training/explore/charts/SPS", "/training/explore/stale_steps",
              "/training/explore/policy_lag",
              "/training/explore/actors/a0/steps_per_s", "/training/explore/actors/a1/steps_per_s",
              "/training/navigate/reward/sparse_nav", "/training/navigate/reward/dense_nav",
              "/training/navigate/episode/goals_reached"):
        assert p in paths, (p, sorted(paths))
    assert "/viewport" in paths  # the blueprint travels with the stream


def test_an_evaluation_recording_holds_every_goal(live_run, tmp_path, cli):
    run, _ = live_run
    rrd = str(tmp_path / "eval.rrd")
    r = cli("eval", run, "--rerun", rrd, "--json")
    assert r.returncode == 0, r.stderr[-2000:]
    n = json.loads(r.stdout)["n_goals"]
    _verify(rrd)
    paths = _entities(rrd)
    for p in ("/agent/view", "/agent/goal", "/map/goal", "/map/path", "/map/walls", "/events", "/eval/success"):
        assert p in paths, (p, sorted(paths))
    assert {p for p in paths if p.startswith("/eval/goal/")} == {f"/eval/goal/{k:03d}/path" for k in range(n)}


def test_a_recording_of_a_run_and_its_layout_file_verify(live_run, tmp_path, cli):
    run, _ = live_run
    rrd = str(tmp_path / "run.rrd")
    r = cli("dashboard", run, "--out", rrd, "--steps", "20")
    assert r.returncode == 0, r.stderr[-2000:]
    assert json.loads(r.stdout.splitlines()[-1])["blueprint"] == str(tmp_path / "run.rbl")
    for f in (rrd, str(tmp_path / "run.rbl")):
        _verify(f)
    assert {"/map/walls", "/map/smb", "/agent/view", "/training/explore/reward/curiosity"} <= _entities(rrd)


def test_the_summary_states_each_stage_worked_by_hand(tmp_path):
    rows = [{"stage": "rnet", "update": 0, "env_steps": 100, "rnet/train_accuracy": 0.8123},
            *({"stage": "explore", "update": u, "env_steps": 100 + 50 * u, "episode/coverage_m2": float(u),
               "episode/memory_size": 2.0 * u} for u in range(1, 8)),
            {"stage": "navigate", "update": 1, "env_steps": 500, "episode/goals_reached": 1.0,
             "episode/reached_within_1m": 0.5},
            {"stage": "navigate", "update": 2, "env_steps": 600, "episode/goals_reached": 2.0,
             "episode/reached_within_1m": 0.25}]
    (tmp_path / "metrics.jsonl").write_text("".join(json.dumps(r) + "\n" for r in rows))
    (tmp_path / "log.txt").write_text("10:00:00 stage rnet -> explore after 12 s\n"
                                      "10:01:00 stage explore -> navigate after 60 s\n"
                                      "10:02:00 stage navigate -> done after 30 s\n")
    s = run_summary(str(tmp_path))
    assert s["env_steps"] == 600 and not s["finished"]
    assert s["stages"]["rnet"] == {"updates": 0, "train_pair_accuracy": 0.8123, "seconds": 12}
    # explore: the last 5 of 7 updates, coverage 3..7 -> 5.0, SMB 6..14 -> 10.0
    assert s["stages"]["explore"] == {"updates": 7, "coverage_m2": 5.0, "memory_size": 10.0, "seconds": 60}
    assert s["stages"]["navigate"] == {"updates": 2, "goals_reached": 1.5, "reached_within_1m": 0.375,
                                       "seconds": 30}
    text = format_summary(s, rc=3)
    assert text.splitlines()[0] == f"selfnav train: stopped (learner exit code 3), 600 env steps, run folder {tmp_path}"
    assert "train pair accuracy 0.812   (12 s)" in text
    assert "coverage 5.0 m2, SMB 10.0 entries per episode (last 5 updates of 7)   (60 s)" in text
    assert "1.50 goals reached per episode by R's judgement, 38% of them truly within 1 m" in text
    assert f"selfnav dashboard {tmp_path} --serve" in text and f"selfnav eval {tmp_path}" in text


def test_train_with_dashboard_serves_a_viewer_and_ends_with_the_summary(tmp_path):
    out = str(tmp_path / "run")
    proc = subprocess.Popen([sys.executable, "-m", "selfnav", "train", "--preset", "tiny", "--house", "1", "--mode",
                             "debug", "--out", out, "--dashboard", "--no-progress"], stdout=subprocess.PIPE,
                            stderr=subprocess.DEVNULL, stdin=subprocess.DEVNULL, text=True)
    first = proc.stdout.readline()
    url = re.match(r"dashboard: open (http://127\.0\.0\.1:\d+/\?url=rerun%2Bhttp%3A%2F%2F127\.0\.0\.1%3A\d+"
                   r"%2Fproxy)$", first.strip())
    assert url, first
    with urllib.request.urlopen(url.group(1).split("?")[0], timeout=30) as r:  # served while the run goes on
        assert r.status == 200 and b"Rerun" in r.read()
    rest, _ = proc.communicate(timeout=600)
    assert proc.returncode == 0, rest
    assert "selfnav train: finished" in rest and f"selfnav dashboard {out} --serve" in rest
    assert rest.strip().splitlines()[-1].startswith("dashboard: still served at http://127.0.0.1:")
