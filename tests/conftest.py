import os

os.environ.setdefault("OMP_NUM_THREADS", "1")

import sys  # noqa: E402
import time  # noqa: E402
import traceback  # noqa: E402
from types import SimpleNamespace  # noqa: E402

import numpy as np  # noqa: E402
import pytest  # noqa: E402
import torch  # noqa: E402

from selfnav.agent.config import preset  # noqa: E402
from selfnav.learner.core import LearnerCore  # noqa: E402
from selfnav.sim.houses import HouseSpec, Material, Pose, Room, Solid  # noqa: E402


def core_with_walks(tmp_path, sampler="groups", log=lambda s: None) -> LearnerCore:
    """A tiny-preset learner holding random walks of noise, its actors told to stop walking: its next step trains
    R (with rnet.sampler = sampler)."""
    cfg = preset("tiny")
    cfg.rnet.sampler = sampler
    core = LearnerCore(cfg, "r", str(tmp_path), log=log)
    rng = np.random.default_rng(0)
    e, r = cfg.env, cfg.rnet
    core.walks = [rng.integers(0, 256, (r.walk_len, e.height, e.width, 3), dtype=np.uint8) for _ in range(r.n_walks)]
    core.paused = True  # the actors were told to stop walking: the next step trains R
    return core


def hand_plan(door=(1.0, 2.0), with_wall=True) -> HouseSpec:
    """A 6 m x 3 m room split at x = 3 by a wall with a door from y = door[0] to door[1] (no furniture)."""
    mats = (Material("plain", (200, 200, 200), (180, 180, 180), 1.0, 1),)
    t = 0.05
    solids = [Solid("box", (0, 0, 0), (t, 3, 2.5), 0, True, "wall"), Solid("box", (6 - t, 0, 0), (6, 3, 2.5), 0,
                                                                             True, "wall"),
              Solid("box", (0, 0, 0), (6, t, 2.5), 0, True, "wall"), Solid("box", (0, 3 - t, 0), (6, 3, 2.5), 0,
                                                                            True, "wall")]
    if with_wall:
        solids += [Solid("box", (3 - t, 0, 0), (3 + t, door[0], 2.5), 0, True, "wall"),
                   Solid("box", (3 - t, door[1], 0), (3 + t, 3, 2.5), 0, True, "wall")]
    return HouseSpec(seed=0, n_floors=1, wall_height=2.5, storey_height=2.8, footprint=(0, 0, 6, 3),
                     materials=mats, rooms=(Room(0, 0, "hall", (0, 0, 6, 3), 0, 0, 0),), solids=tuple(solids),
                     stairs=(), start=Pose(0.5, 1.5, 0, 0.0))


@pytest.fixture
def plan():
    return hand_plan()


def wait_until(cond, timeout: float = 10.0, poll: float = 0.01) -> bool:
    """Poll cond() until it holds or the deadline passes (never a bare sleep)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if cond():
            return True
        time.sleep(poll)
    return False


@pytest.fixture
def cli(capsys):
    """cli(*args): `selfnav ARGS` run in this process as the interpreter would run it, -> (returncode, stdout,
    stderr). A subprocess per call spent seconds importing torch, PyBullet and Zenoh; the commands that start
    learners and actors, or need their own process, keep a subprocess."""
    from selfnav.cli import main

    def run(*args):
        capsys.readouterr()
        threads = torch.get_num_threads()
        try:
            rc = main([str(a) for a in args])
        except SystemExit as e:  # a message is printed to stderr, status 1, as the interpreter does
            rc = e.code if e.code is None or isinstance(e.code, int) else print(e.code, file=sys.stderr) or 1
        except Exception:  # noqa: BLE001 - an uncaught error: its traceback on stderr and status 1, as a process
            traceback.print_exc()
            rc = 1
        finally:
            torch.set_num_threads(threads)  # eval and rnet set --threads for the process
        out, err = capsys.readouterr()
        return SimpleNamespace(returncode=rc or 0, stdout=out, stderr=err)

    return run
