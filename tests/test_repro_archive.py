"""The reproduction's archive (`runtime/repro_archive.py`): what it keeps of a finished seed, and how it is given back."""

import json
import os

import pytest

from selfnav.runtime.repro_archive import ArchiveMismatch, restore_house, save_seed


def _write(path, text):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as f:
        f.write(text)


def _host(started):
    return {"started": started, "cpu": "Test CPU", "cores": 2, "torch_cpu": "AVX2", "g_frames_per_s": 300.0}


def _seed_folder(house):
    _write(house / "evalset.npz", "goals")
    _write(house / "timings.json", json.dumps({"train ours_dense": 10.0, "evaluate": 3.0}))
    _write(house / "hosts.json", json.dumps([_host("2026-12-20 08:00:00")]))
    _write(house / "ours_dense" / "eval.json", json.dumps({"spl": 0.25}))
    _write(house / "ours_dense" / "rnet_eval.json", "{}")
    _write(house / "ours_dense" / "checkpoints" / "final.pt", "weights")
    _write(house / "ours_dense" / "metrics.jsonl", "\n".join(json.dumps(r) for r in [
        {"stage": "explore", "update": 1, "env_steps": 64, "reward/curiosity": 0.5, "episode/coverage_m2": 12.0,
         "losses/policy": 0.1, "time/sps": 300.0},
        {"stage": "navigate", "update": 2, "env_steps": 128, "episode/oracle_goals_reached": 1.0}]) + "\n")
    _write(house / "seed_1" / "ours_dense" / "eval.json", json.dumps({"spl": 0.5}))


def test_save_keeps_results_and_the_report_columns_only(tmp_path):
    house, arch = tmp_path / "run" / "house_7", tmp_path / "arch" / "house_7"
    _seed_folder(house)
    save_seed(str(house), str(house), str(arch))
    assert json.load(open(arch / "ours_dense" / "eval.json")) == {"spl": 0.25}
    assert (arch / "ours_dense" / "rnet_eval.json").exists() and (arch / "evalset.npz").read_text() == "goals"
    assert not (arch / "ours_dense" / "checkpoints").exists()
    assert not (arch / "seed_1").exists()  # only the seed asked for
    rows = [json.loads(line) for line in open(arch / "ours_dense" / "metrics.jsonl")]
    assert rows == [{"stage": "explore", "update": 1, "env_steps": 64, "reward/curiosity": 0.5,
                     "episode/coverage_m2": 12.0},
                    {"stage": "navigate", "update": 2, "env_steps": 128, "episode/oracle_goals_reached": 1.0}]
    save_seed(str(house), str(house / "seed_1"), str(arch))
    assert json.load(open(arch / "seed_1" / "ours_dense" / "eval.json")) == {"spl": 0.5}


def test_restore_gives_back_what_is_missing_and_merges_timings(tmp_path):
    house, arch = tmp_path / "run" / "house_7", tmp_path / "arch" / "house_7"
    _seed_folder(house)
    save_seed(str(house), str(house), str(arch))
    fresh = tmp_path / "fresh" / "house_7"
    _write(fresh / "timings.json", json.dumps({"train ours_dense (seed 1)": 5.0, "evaluate": 4.0}))
    _write(fresh / "hosts.json", json.dumps([_host("2026-12-22 00:46:00")]))  # the machine that goes on
    _write(fresh / "ours_dense" / "eval.json", json.dumps({"spl": 0.75}))  # its own: kept
    written = restore_house(str(arch), str(fresh))
    assert str(fresh / "ours_dense" / "rnet_eval.json") in written
    assert json.load(open(fresh / "ours_dense" / "eval.json")) == {"spl": 0.75}
    assert json.load(open(fresh / "timings.json")) == {"train ours_dense": 10.0, "evaluate": 4.0,
                                                        "train ours_dense (seed 1)": 5.0}
    assert json.load(open(fresh / "hosts.json")) == [_host("2026-12-20 08:00:00"), _host("2026-12-22 00:46:00")]
    save_seed(str(fresh), str(fresh), str(arch))  # and the archive keeps both machines
    assert json.load(open(arch / "hosts.json")) == [_host("2026-12-20 08:00:00"), _host("2026-12-22 00:46:00")]
    assert restore_house(str(tmp_path / "none"), str(fresh)) == []


def test_an_archive_of_another_eval_set_is_refused(tmp_path):
    house, arch = tmp_path / "run" / "house_7", tmp_path / "arch" / "house_7"
    _seed_folder(house)
    save_seed(str(house), str(house), str(arch))
    other = tmp_path / "other" / "house_7"
    _write(other / "evalset.npz", "other goals")
    with pytest.raises(ArchiveMismatch, match="evalset.npz differs"):
        restore_house(str(arch), str(other))
    assert (other / "evalset.npz").read_text() == "other goals"
