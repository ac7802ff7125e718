"""A learner asked to stop (SIGTERM sets its stop event) while stage 1 trains R stops between two SGD steps, not
minutes later when the training ends (compose's 10 s stop grace would kill it first)."""

import threading

import pytest
import torch

from selfnav.protocol.transport import InProcBus, InProcTransport
from selfnav.runtime.workers import LearnerWorker
from tests.conftest import core_with_walks


def _weights(core):
    return {k: v.clone() for k, v in core.models["rnet"].state_dict().items()}


@pytest.mark.parametrize("sampler", ["groups", "pairs"])
def test_stage_one_stops_between_sgd_steps_and_leaves_r_untrained(tmp_path, sampler):
    lines = []
    core = core_with_walks(tmp_path, sampler, lines.append)
    before = _weights(core)
    asked = []
    core.should_stop = lambda: asked.append(1) or len(asked) > 3  # three SGD steps, then a stop
    assert core.step() == []
    assert len(asked) == 4  # asked before every step, and it stopped at the first "yes"
    assert core.stage == "rnet" and core.versions["rnet"] == -1
    after = core.models["rnet"].state_dict()
    assert all(torch.equal(before[k], after[k]) for k in before)  # the three steps were undone
    assert "R's training stopped in epoch 1" in lines[-1] and "walks again" in lines[-1]


def test_without_a_stop_stage_one_trains_and_the_explore_stage_begins(tmp_path):
    lines = []
    core = core_with_walks(tmp_path, "groups", lines.append)
    core.cfg.rnet.epochs = 2
    before = _weights(core)
    msgs = core.step()
    assert core.stage == "explore" and {m.type for m in msgs} == {"weights", "control"}
    epochs = 2
    progress = [s for s in lines if s.startswith("stage rnet: epoch ")]  # the log shows R's SGD moving, epoch by epoch
    assert [s.split(",")[0] for s in progress] == [f"stage rnet: epoch {e}/{epochs}" for e in range(1, epochs + 1)]
    assert progress[-1].endswith("about 0 s left")
    after = core.models["rnet"].state_dict()
    assert not all(torch.equal(before[k], after[k]) for k in before)


def test_the_learner_worker_returns_when_its_stop_event_is_set_during_r_training(tmp_path):
    stop = threading.Event()
    lines = []

    def log(s):
        lines.append(s)
        if "training R on" in s:  # the stop arrives just as R's training starts
            stop.set()

    core = core_with_walks(tmp_path, "groups", log)
    worker = LearnerWorker(InProcTransport(InProcBus()), core, log=log)
    worker.run(stop)  # returns: without the stop check it would first train every epoch and start exploring
    assert core.stage == "rnet"
    assert any("R's training stopped in epoch 1" in s for s in lines)
