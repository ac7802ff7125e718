"""The memory graph's fidelity to geodesic distance (`selfnav graph`): rank correlation, pair connectivity, and where
the SMB entries are placed."""

import json
import math
import re

import numpy as np
import pytest
import torch

from selfnav.agent.config import preset
from selfnav.agent.memory import MemoryGraph
from selfnav.agent.models import build_models
from selfnav.cli import main
from selfnav.evaluation.agents import PolicyAgent
from selfnav.evaluation.graph_fidelity import (explore_graph, fidelity, format_graph_report, graph_distances,
                                               graph_report, spearman)
from selfnav.evaluation.run_eval import eval_env


def test_spearman_against_hand_values():
    assert spearman([1, 2, 3, 4], [10, 20, 30, 40]) == pytest.approx(1.0)
    assert spearman([1, 2, 3, 4], [4, 3, 2, 1]) == pytest.approx(-1.0)
    # ties take their mean rank: a = ranks [0.5, 0.5, 2, 3], b = ranks [0, 1, 2, 3]; Pearson of those ranks
    ra, rb = np.array([0.5, 0.5, 2, 3]), np.arange(4.0)
    assert spearman([1, 1, 2, 3], [5, 6, 7, 8]) == pytest.approx(np.corrcoef(ra, rb)[0, 1])
    assert spearman([1, 2], [1, 2]) is None and spearman([1, 1, 1], [1, 2, 3]) is None


def test_fidelity_of_a_chain_graph():
    g = MemoryGraph()
    for _ in range(4):
        g.add_node()
    for a in range(3):
        g.add_edge(a, a + 1)  # a corridor walked once, one way
    L = graph_distances(g)
    assert L[0, 3] == 3 and math.isinf(L[3, 0])
    D = 2.0 * np.abs(np.subtract.outer(np.arange(4), np.arange(4)))  # entries 2 m apart
    f = fidelity(L, D)
    assert f["connected"] == pytest.approx(0.5)  # only forward pairs, 6 of 12
    assert f["spearman"] == pytest.approx(1.0) and f["m_per_edge"] == pytest.approx(2.0)
    D[0, 3] = 0.5  # a shortcut the graph does not know: the ranks disagree
    assert fidelity(L, D)["spearman"] < 1.0


class Forward(PolicyAgent):
    """The run's agent (its R fills the memory) walking straight ahead."""

    def act(self, obs, t, goal_view=None):
        super().act(obs, t, goal_view)
        return 0


@pytest.fixture(scope="module")
def setup():
    cfg = preset("tiny")
    env = eval_env(1, cfg)
    yield cfg, env
    env.close()


def test_an_entry_is_placed_where_it_was_seen(setup):
    cfg, env = setup
    cfg.memory.capacity = 1  # only x_0 enters: every later step localises to it
    agent = Forward(build_models(cfg), cfg)
    obs, _ = env.reset(seed=0)
    start = env.unwrapped.state
    res = explore_graph(env, agent, steps=12, seed=0)
    assert res["entries"] == 1 and res["edges"] == 0
    assert res["entry_xy"][0] == pytest.approx([start.x, start.y])  # before the first step, not after it
    assert res["localisation_m"]["median"] > 0


def test_every_view_entering_makes_a_chain(setup):
    cfg, env = setup
    cfg.memory.capacity = 64
    agent = Forward(build_models(cfg), cfg)
    agent.memory.tau = 1.01  # every view is novel
    res = explore_graph(env, agent, steps=20, seed=0)
    assert res["entries"] == 20 and res["edges"] == 19
    assert res["connected"] == pytest.approx(0.5)
    assert res["edge_m"]["p90"] <= cfg.env.forward_step + 1e-6  # consecutive entries are one step apart at most
    assert res["localisation_m"]["median"] is None and res["localisation_far"] is None


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    """A run folder as `selfnav train` leaves it, with untrained weights: its config, house and final checkpoint."""
    run = tmp_path_factory.mktemp("run")
    cfg = preset("tiny")
    (run / "checkpoints").mkdir()
    torch.save({"config": cfg.to_dict(), "models": {k: m.state_dict() for k, m in build_models(cfg).items()}},
               run / "checkpoints" / "final.pt")
    (run / "house.json").write_text(json.dumps({"house": 1}))
    return str(run)


def test_graph_report_takes_the_steps_and_the_insertion_threshold_it_is_given(tiny_run):
    only_first = graph_report(tiny_run, episodes=1, steps=15, tau=1e-9)  # nothing is that novel but x_0
    assert only_first["steps"] == 15 and only_first["tau"] == 1e-9
    assert only_first["mean"]["entries"] == 1 and only_first["mean"]["edges"] == 0
    every = graph_report(tiny_run, episodes=2, steps=15, tau=1 - 1e-9)  # every view is novel
    assert every["mean"]["entries"] == 15 and len(every["episodes"]) == 2
    default = graph_report(tiny_run, episodes=1)
    assert default["steps"] == preset("tiny").stages.nav_explore_steps and default["tau"] == preset("tiny").memory.tau
    assert "at tau 0.5" in format_graph_report(default)


def test_graph_cli_names_a_bad_flag(tiny_run, capsys):
    with pytest.raises(SystemExit, match=re.escape("--tau must be in (0, 1), got 1.5")):
        main(["graph", tiny_run, "--tau", "1.5"])
    with pytest.raises(SystemExit):
        main(["graph", tiny_run, "--steps", "0"])
    assert "argument --steps: must be a whole number of at least 1, got '0'" in capsys.readouterr().err
