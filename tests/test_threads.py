"""The learner's torch threads: all of them while R trains (the actors wait), the cores the actors leave while the
PPO stages run (two 2-thread torch processes on 2 cores each run at a few percent of their speed alone:
docs/results/throughput_cpu_h2/bench_threads.py)."""

import pytest
import torch

from selfnav.cli import main
from selfnav.runtime import runs
from tests.conftest import core_with_walks


def test_ppo_threads_are_the_cores_the_actors_leave():
    assert runs.ppo_threads(2, 2, cores=2) == 1
    assert runs.ppo_threads(2, 1, cores=2) == 1
    assert runs.ppo_threads(2, 2, cores=16) == 2  # never more than asked for
    assert runs.ppo_threads(8, 2, cores=16) == 8
    assert runs.ppo_threads(8, 12, cores=16) == 4
    assert runs.ppo_threads(2, 4, cores=2) == 1  # at least one


def test_the_threads_follow_the_stage_when_r_is_trained(tmp_path):
    core = core_with_walks(tmp_path)
    before = torch.get_num_threads()
    seen = []
    try:
        torch.set_num_threads(2)
        hook = runs.stage_threads(2, 1)
        core.on_stage = lambda stage: (hook(stage), seen.append((stage, torch.get_num_threads())))
        core.on_stage(core.stage)
        assert torch.get_num_threads() == 2
        core.step()  # R trains, then the exploration stage begins
        assert core.stage == "explore"
        assert seen == [("rnet", 2), ("explore", 1)]
    finally:
        torch.set_num_threads(before)


def test_a_thread_count_below_one_is_named_before_anything_starts(tmp_path, capsys):
    for argv, flag in ((["train", "--preset", "tiny", "--threads", "0", "--out", str(tmp_path / "a")], "--threads"),
                       (["learner", "--ppo-threads", "x", "--out", str(tmp_path / "b")], "--ppo-threads")):
        with pytest.raises(SystemExit) as e:
            main(argv)
        assert e.value.code == 2
        assert f"argument {flag}: must be a whole number of at least 1" in capsys.readouterr().err
    assert not any(tmp_path.iterdir())  # no run folder was made
