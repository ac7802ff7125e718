import math

import numpy as np
import pytest

from selfnav.agent.rewards import (DenseNavTracker, OracleProgress, curiosity_reward, dense_nav_rewards, ec_reward,
                                   oracle_coverage_reward, oracle_goal_reward, sparse_nav_reward)

INF = math.inf


def test_curiosity_discrete_bonus():
    assert curiosity_reward(0.3, tau=0.5, alpha=2.0) == 2.0
    assert curiosity_reward(0.5, tau=0.5, alpha=2.0) == 0.0  # strict: s must be below tau
    assert curiosity_reward(0.0, tau=0.5, alpha=1.0) == 1.0  # empty memory: s = 0
    assert curiosity_reward(0.1, tau=0.5, alpha=1.0, memory_full=True) == 0.0


def test_ec_continuous_bonus():
    assert ec_reward(0.25, alpha=2.0, beta=0.5) == pytest.approx(0.5)
    assert ec_reward(0.75, alpha=1.0, beta=0.5) == pytest.approx(-0.25)


def test_sparse_navigation():
    assert sparse_nav_reward(0.9, tau=0.5, beta=3.0) == 3.0
    assert sparse_nav_reward(0.5, tau=0.5, beta=3.0) == 0.0


def _slow_reference(l):
    """Eq. 7 read literally on finite sequences: r_t = max(0, min_{t'<t} l_t' - l_t)."""
    return [0.0 if t == 0 else max(0.0, min(l[:t]) - l[t]) for t in range(len(l))]


def test_dense_navigation_hand_worked():
    l = [5, 4, 4, 6, 3, 5, 2]
    assert list(dense_nav_rewards(l)) == [0, 1, 0, 0, 1, 0, 1]
    assert dense_nav_rewards(l).sum() == l[0] - min(l)  # the initial graph distance when the goal is reached (0)
    rng = np.random.default_rng(0)
    for _ in range(20):
        seq = list(rng.integers(0, 10, 30).astype(float))
        assert list(dense_nav_rewards(seq)) == _slow_reference(seq)


def test_dense_navigation_unreachable_and_online():
    l = [INF, INF, 5, INF, 3, 0]
    r = dense_nav_rewards(l)
    assert list(r) == [0, 0, 0, 0, 2, 3]
    tr = DenseNavTracker()
    assert [tr(x) for x in l] == list(r)
    assert dense_nav_rewards([INF, INF]).sum() == 0


def test_dense_progress_rule_hand_worked():
    """The signed variant: l = 5, 4, 4, 6, 3, 5, 2 pays l_{t-1} - l_t = 0, 1, 0, -2, 3, -2, 3, which sum to
    l_0 - l_T (a detour earns nothing net), where eq. 7's minima pay 1 + 1 + 1 for the same walk. Unreachable steps
    pay 0 and the next finite step pays from the last finite one; the online tracker gives the same numbers."""
    l = [5, 4, 4, 6, 3, 5, 2]
    assert list(dense_nav_rewards(l, "progress")) == [0, 1, 0, -2, 3, -2, 3]
    assert dense_nav_rewards(l, "progress").sum() == l[0] - l[-1]
    u = [INF, 5, INF, 7, 3, INF]
    assert list(dense_nav_rewards(u, "progress")) == [0, 0, 0, -2, 4, 0]
    tr = DenseNavTracker("progress")
    assert [tr(x) for x in u] == list(dense_nav_rewards(u, "progress"))
    tr.reset()
    assert tr(9) == 0 and tr(8) == 1  # a new goal starts from its own first distance
    rng = np.random.default_rng(1)
    for _ in range(20):  # a random walk's rewards telescope: first finite distance minus last
        seq = list(rng.integers(0, 10, 30).astype(float))
        assert dense_nav_rewards(seq, "progress").sum() == seq[0] - seq[-1]
    with pytest.raises(ValueError, match="dense reward rule must be one of"):
        DenseNavTracker("signed")


def test_oracle_rewards():
    assert oracle_coverage_reward(True) == 1.0 and oracle_coverage_reward(False) == 0.0
    assert oracle_goal_reward(0.99) == 10.0 and oracle_goal_reward(1.0) == 0.0
    assert oracle_goal_reward(INF) == 0.0


def test_oracle_progress_hand_worked():
    """Start 5 m away; true distances 4, 4.5, 3, inf, 2 pay 2 per metre of new minimum: 2, 0, 2, 0, 2, which sum to
    2 * (5 - 2). A new goal starts again from its own distance."""
    p = OracleProgress(per_metre=2.0)
    p.start(5.0)
    assert [p(d) for d in (4.0, 4.5, 3.0, INF, 2.0)] == [2.0, 0.0, 2.0, 0.0, 2.0]
    p.start(6.0)  # the next goal: its first step closer pays from 6, not from the old minimum 2
    assert p(5.5) == 1.0
    p.start(INF)  # a goal not yet reachable: nothing pays until a finite distance is seen
    assert p(3.0) == 0.0 and p(2.5) == 1.0


def test_sparse_reward_with_the_graph_rule():
    from selfnav.agent.rewards import sparse_nav_reward

    assert sparse_nav_reward(0.95, 0.9, 2.0) == 2.0  # eq. 6 alone
    assert sparse_nav_reward(0.95, 0.9, 2.0, prev_length=1, max_edges=1) == 2.0
    assert sparse_nav_reward(0.95, 0.9, 2.0, prev_length=3, max_edges=1) == 0.0  # a look-alike far on the graph
    assert sparse_nav_reward(0.95, 0.9, 2.0, prev_length=float("inf"), max_edges=1) == 0.0
    assert sparse_nav_reward(0.5, 0.9, 2.0, prev_length=0, max_edges=1) == 0.0


def test_sparse_reward_held_over_steps():
    from selfnav.agent.rewards import reach_streak, sparse_nav_reward

    streak, paid = 0, []
    for p in (0.9, 0.4, 0.9, 0.95, 0.99, 0.3):  # one look-alike passed by, then three views like the goal
        streak = reach_streak(streak, p, 0.5)
        paid.append(sparse_nav_reward(p, 0.5, 2.0, streak=streak, steps=2))
    assert paid == [0.0, 0.0, 0.0, 2.0, 2.0, 0.0]
    assert reach_streak(3, 0.5, 0.5) == 0  # R at tau is not above it: eq. 6's strict inequality ends the streak
    assert sparse_nav_reward(0.9, 0.5, 2.0, streak=1, steps=1) == 2.0  # eq. 6: one step is enough
    assert sparse_nav_reward(0.4, 0.5, 2.0, streak=5, steps=2) == 0.0  # a streak never pays a view below tau
