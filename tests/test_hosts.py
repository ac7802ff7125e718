"""The machines a reproduction ran on (`evaluation/hosts.py`): their records, files and the report's table."""

import json

import pytest
import torch

from selfnav.agent.config import preset
from selfnav.evaluation import hosts as hosts_mod
from selfnav.evaluation.hosts import (FIELDS, HostRecorder, add_host, calibrate_g, describe_host, load_hosts,
                                      merge_hosts)


def _record(started, speed=100.0):
    return {"started": started, "cpu": "Test CPU", "cores": 2, "torch_cpu": "AVX2", "g_frames_per_s": speed}


def test_the_calibration_times_g_on_one_thread_and_gives_the_threads_back():
    torch.set_num_threads(2)
    cfg = preset("tiny")
    fast = calibrate_g(cfg, seconds=0.3, batch=4)
    assert torch.get_num_threads() == 2
    cfg.env.height, cfg.env.width = 4 * cfg.env.height, 4 * cfg.env.width  # 16x the pixels: fewer frames a second
    assert 0 < calibrate_g(cfg, seconds=0.3, batch=4) < fast
    rec = describe_host(preset("tiny"), seconds=0.2)
    assert set(rec) == set(FIELDS) and rec["cores"] >= 1 and rec["g_frames_per_s"] > 0 and rec["cpu"]


def test_hosts_files_append_merge_and_name_a_malformed_one(tmp_path):
    path = str(tmp_path / "hosts.json")
    assert load_hosts(path) == []
    add_host(path, _record("2026-12-22 01:00:00"))
    add_host(path, _record("2026-12-20 08:00:00", 400.0))
    add_host(path, _record("2026-12-22 01:00:00"))  # the same record again: kept once
    assert [r["started"] for r in load_hosts(path)] == ["2026-12-20 08:00:00", "2026-12-22 01:00:00"]
    assert merge_hosts([_record("b")], [_record("a"), _record("b")]) == [_record("a"), _record("b")]
    for bad, why in (('[{"started": ', "not a hosts file"), ('{"cpu": "x"}', "expected a list of records"),
                     ('[{"started": "x", "cpu": "y"}]', "cores, torch_cpu, g_frames_per_s")):
        (tmp_path / "hosts.json").write_text(bad)
        with pytest.raises(ValueError, match=why) as e:
            load_hosts(path)
        assert "hosts.json" in str(e.value)
        assert (tmp_path / "hosts.json").read_text() == bad  # left as it was


def test_each_house_gets_a_record_stamped_when_its_work_starts_and_the_machine_is_measured_once(tmp_path,
                                                                                                monkeypatch):
    calls = []
    monkeypatch.setattr(hosts_mod, "calibrate_g", lambda cfg, seconds: calls.append(seconds) or 500.0)
    times = iter(["2026-12-22 12:41:00", "2026-12-22 14:28:00", "2026-12-22 15:34:00"])
    rec = HostRecorder(preset("tiny"), seconds=0.1, clock=lambda: next(times))
    a, b = str(tmp_path / "a.json"), str(tmp_path / "b.json")
    first, measured = rec.record(a)
    assert measured and first["started"] == "2026-12-22 12:41:00" and first["g_frames_per_s"] == 500.0
    second, measured = rec.record(b)  # the next house, hours later in the same process
    assert not measured and second["started"] == "2026-12-22 14:28:00" and calls == [0.1]
    assert {k: v for k, v in second.items() if k != "started"} == {k: v for k, v in first.items() if k != "started"}
    rec.record(a)  # work on the first house starts again: a second record beside the first
    assert [r["started"] for r in load_hosts(a)] == ["2026-12-22 12:41:00", "2026-12-22 15:34:00"]
    assert [r["started"] for r in load_hosts(b)] == ["2026-12-22 14:28:00"]


def test_the_report_lists_the_hosts_of_each_house(tmp_path):
    from selfnav.evaluation.report import write_report

    results = {"1": {m: {"spl": 0.1, "success": 0.2, "goals": []} for m in ("ours_dense", "random")}}
    hosts = {"1": [_record("2026-12-20 08:00:00", 1075.0), _record("2026-12-22 00:46:00", 275.0)]}
    rep = write_report(str(tmp_path), preset("tiny"), results, hosts=hosts)
    assert rep["hosts"] == hosts and json.load(open(tmp_path / "report.json"))["hosts"] == hosts
    md = (tmp_path / "report.md").read_text()
    assert "## Hosts" in md
    assert "| 1 | 2026-12-20 08:00:00 | Test CPU | 2 | AVX2 | 1075 |" in md
    assert "| 1 | 2026-12-22 00:46:00 | Test CPU | 2 | AVX2 | 275 |" in md
    write_report(str(tmp_path), preset("tiny"), results)  # none recorded: no table
    assert "## Hosts" not in (tmp_path / "report.md").read_text()
