"""--device: auto picks CUDA only when torch sees it, a device this process cannot use is named before anything
starts, and the launcher hands the learner and the actors their own devices. (On this CPU host the networks run on
the CPU either way; the CUDA path itself is checked on a GPU host: deploy/README.md.)"""

from __future__ import annotations

import os

import pytest
import torch

from selfnav.agent.device import DeviceError, resolve_device
from selfnav.cli import main
from selfnav.runtime import feed, runs


def test_auto_takes_cuda_only_when_torch_sees_a_gpu(monkeypatch):
    monkeypatch.setattr(torch.cuda, "is_available", lambda: False)
    assert resolve_device("auto") == torch.device("cpu")
    monkeypatch.setattr(torch.cuda, "is_available", lambda: True)
    assert resolve_device("auto") == torch.device("cuda")
    monkeypatch.setattr(torch.cuda, "device_count", lambda: 2)
    assert resolve_device("cuda:1") == torch.device("cuda:1")
    with pytest.raises(DeviceError, match="only 2 CUDA device"):
        resolve_device("cuda:2")


def test_a_device_that_cannot_be_used_is_named(monkeypatch):
    monkeypatch.setattr(torch.cuda, "is_available", lambda: False)
    with pytest.raises(DeviceError, match="sees no CUDA device"):
        resolve_device("cuda")
    for bad in ("gpu", "cuda:x", "CPU", ""):
        with pytest.raises(DeviceError, match="auto, cpu, cuda or cuda:N"):
            resolve_device(bad)


def test_the_cli_refuses_a_bad_device_before_starting(monkeypatch, tmp_path, capsys):
    monkeypatch.setattr(torch.cuda, "is_available", lambda: False)
    for argv, said in ((["train", "--preset", "tiny", "--device", "cuda", "--out", str(tmp_path / "r")],
                        "selfnav train: --device cuda: torch"),
                       (["train", "--preset", "tiny", "--actor-device", "tpu", "--out", str(tmp_path / "r")],
                        "selfnav train: --actor-device must be auto, cpu, cuda or cuda:N, got 'tpu'"),
                       (["learner", "--preset", "tiny", "--device", "cuda", "--out", str(tmp_path / "r")],
                        "selfnav learner: --device cuda: torch"),
                       (["actor", "--preset", "tiny", "--device", "gpu"],
                        "selfnav actor: --device must be auto, cpu, cuda or cuda:N, got 'gpu'")):
        with pytest.raises(SystemExit) as e:
            main(argv)
        assert str(e.value).startswith(said), (argv, str(e.value))
    assert not (tmp_path / "r").exists()  # nothing was started or written


class _FakeProc:
    """A learner or actor that the launcher starts: records its command line; the learner says it listens and
    exits 0 after a few polls."""
    started: list[list[str]] = []

    def __init__(self, argv, stdout=None, **_):
        self.argv, self.pid, self.returncode, self.polls = list(argv), 4242, None, 0
        _FakeProc.started.append(self.argv)
        if "learner" in argv:
            out, ep = argv[argv.index("--out") + 1], argv[argv.index("--listen") + 1]
            with open(os.path.join(out, "log.txt"), "a") as f:
                f.write(f"learner listening on ['{ep}']\n")

    def poll(self):
        self.polls += 1
        if "learner" in self.argv and self.polls > 3:
            self.returncode = 0
        return self.returncode

    def send_signal(self, sig):
        self.returncode = 0

    def wait(self, timeout=None):
        self.returncode = 0 if self.returncode is None else self.returncode
        return self.returncode

    def kill(self):
        self.returncode = -9


def test_the_launcher_gives_the_learner_and_the_actors_their_devices_and_threads(monkeypatch, tmp_path):
    _FakeProc.started = []
    monkeypatch.setattr(runs.subprocess, "Popen", _FakeProc)
    rc = runs.launch(["--preset", "tiny"], str(tmp_path / "run"), 2, "r", device="cuda:1", actor_device="cpu",
                     log=lambda s: None, progress=False, learner_threads=1)
    assert rc == 0
    learner = [a for a in _FakeProc.started if "learner" in a]
    actors = [a for a in _FakeProc.started if "actor" in a]
    assert len(learner) == 1 and len(actors) == 2
    assert learner[0][learner[0].index("--device") + 1] == "cuda:1"
    assert all(a[a.index("--device") + 1] == "cpu" for a in actors)
    assert learner[0][learner[0].index("--threads") + 1] == "1"
    assert learner[0][learner[0].index("--ppo-threads") + 1] == str(runs.ppo_threads(1, 2))


def test_learner_capacity_worked_by_hand():
    rows = [{"stage": "rnet", "update": 0},
            {"stage": "explore", "update": 1, "time/update_s": 2.0, "batch_steps": 1000},
            {"stage": "explore", "update": 2, "time/update_s": 3.0, "batch_steps": 1500},
            {"stage": "explore", "update": 3, "time/update_s": 4.0, "batch_steps": 1200},
            {"stage": "navigate", "update": 1, "charts/SPS": 5.0},  # an older row without the timing: skipped
            {"stage": "navigate", "update": 2, "time/update_s": 0.5, "batch_steps": 100}]
    cap = feed.learner_capacity(rows)
    # explore: (1000 + 1500 + 1200) steps / (2 + 3 + 4) s = 411.1; median update 3 s; mean 1233.3 steps
    assert cap["explore"] == {"updates": 3, "update_s_median": 3.0, "steps_per_update": 1233.3,
                              "learner_steps_per_s": 411.1}
    assert cap["navigate"] == {"updates": 1, "update_s_median": 0.5, "steps_per_update": 100.0,
                               "learner_steps_per_s": 200.0}
    assert feed.learner_capacity([{"stage": "explore", "update": 1}]) == {}
