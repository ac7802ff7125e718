"""The memory graph's fidelity to geodesic distance (`selfnav graph`): rank correlation, pair connectivity, and where
the SMB entries are placed."""

import math

import numpy as np
import pytest

from selfnav.agent.config import preset
from selfnav.agent.memory import MemoryGraph
from selfnav.agent.models import build_models
from selfnav.evaluation.agents import PolicyAgent
from selfnav.evaluation.graph_fidelity import explore_graph, fidelity, graph_distances, spearman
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
