"""Every reward of the paper and its baselines, as pure functions of plain numbers or arrays.

Intrinsic rewards (what the agent may use): `curiosity_reward` (ours, eq. 3), `ec_reward` (Episodic Curiosity's
continuous bonus), `sparse_nav_reward` (eq. 6), `dense_nav_rewards` (eq. 7, and its signed-progress variant).
Oracle rewards (ground truth, for the supervised baselines only) carry the `oracle_` prefix:
`oracle_coverage_reward`, `oracle_goal_reward` (the paper's), and `OracleProgress` (new minima of the true geodesic
distance: eq. 7's form on the truth, not in the paper).
"""

from __future__ import annotations

import math

import numpy as np


def curiosity_reward(novelty: float, tau: float, alpha: float, memory_full: bool = False) -> float:
    """alpha * 1{s(x_t, M_{t-1}) < tau}: paid when the view enters the SMB. With an empty memory s = 0, so the first
    view is rewarded. A full memory admits nothing and pays nothing (see MemoryConfig.capacity)."""
    return 0.0 if memory_full else alpha * float(novelty < tau)


def ec_reward(novelty: float, alpha: float, beta: float) -> float:
    """Episodic Curiosity's continuous bonus alpha * (beta - s(x_t, M_{t-1})) (Savinov et al.)."""
    return alpha * (beta - novelty)


def sparse_nav_reward(reach_prob: float, tau: float, beta: float, prev_length: float = 0.0,
                      max_edges: int | None = None, streak: int = 1, steps: int = 1) -> float:
    """beta * 1{R(x_t, x*) > tau} (eq. 6): the agent believes it has reached its goal. With max_edges, also
    1{l_{t-1} <= max_edges}: a step earlier its localisation p_{t-1} already stood within max_edges memory-graph
    edges of the goal, so a look-alike view far from the goal does not count (not in the paper). With steps > 1,
    also 1{streak >= steps}: R has exceeded tau on `streak` steps running, this one included, so a single
    look-alike view passed by does not count (not in the paper; `reach_streak` counts them)."""
    near = max_edges is None or prev_length <= max_edges
    return beta * float(reach_prob > tau and near and streak >= steps)


def reach_streak(prev: int, reach_prob: float, tau: float) -> int:
    """How many steps running R(x_t, x*) has exceeded tau, this one included, given the count a step earlier."""
    return prev + 1 if reach_prob > tau else 0


DENSE_RULES = ("minima", "progress")
"""How the dense navigation reward reads the graph distances l_t: minima, eq. 7 (new minima pay, nothing costs);
progress, l_{t-1} - l_t signed (not in the paper: steps away from the goal cost what steps towards it pay)."""


def dense_nav_rewards(lengths, rule: str = "minima") -> np.ndarray:
    """The dense rewards of a sequence of graph distances l_t to the goal.

    minima (eq. 7): r_t = max(0, min_{t' < t} l_{t'} - l_t). r_0 = 0 (there is no earlier distance). Unreachable
    steps (l_t = inf) earn 0 and leave the running minimum as it was; until a finite distance has been seen, the
    running minimum is undefined and rewards are 0. So the rewards sum to (first finite l) - (smallest l reached):
    the graph distance at the start when the goal is reachable. Walking away and back costs nothing but time.

    progress (not in the paper): r_t = l_prev - l_t, l_prev the last finite distance before t, signed: a step away
    costs what a step back pays, so a detour earns nothing net and a wrong localisation's "progress" is paid back
    when it is corrected. The rewards sum to (first finite l) - (last finite l): close to potential-based shaping
    with potential -l (Ng et al. 1999), which leaves the sparse reward's best policy unchanged; exact only at
    discount 1 on a graph that does not change while the goal is pursued.
    """
    tracker = DenseNavTracker(rule)
    return np.array([tracker(l) for l in lengths], dtype=float)


class DenseNavTracker:
    """The online form of `dense_nav_rewards`: one call per step, same numbers."""

    def __init__(self, rule: str = "minima"):
        if rule not in DENSE_RULES:
            raise ValueError(f"dense reward rule must be one of {DENSE_RULES}, got {rule!r}")
        self.rule = rule
        self.ref = math.inf
        """What a step is paid against: minima, the smallest finite distance so far; progress, the last one."""

    def reset(self):
        self.ref = math.inf

    def __call__(self, length: float) -> float:
        if not math.isfinite(length):
            return 0.0
        ref, minima = self.ref, self.rule == "minima"
        self.ref = min(ref, length) if minima else length
        if not math.isfinite(ref):
            return 0.0
        return max(0.0, ref - length) if minima else ref - length


def oracle_coverage_reward(new_cell: bool, bonus: float = 1.0) -> float:
    """The supervised exploration topline's reward: `bonus` for each newly visited 1 m x 1 m cell."""
    return bonus if new_cell else 0.0


def oracle_goal_reward(distance: float, radius: float = 1.0, bonus: float = 10.0) -> float:
    """The supervised navigation baseline's reward: `bonus` when the true distance to the goal is under `radius`.
    An unreachable goal (distance inf) pays nothing."""
    return bonus if distance < radius else 0.0


class OracleProgress:
    """A dense oracle reward for the supervised navigation baseline (not in the paper, which pays only the arrival):
    `per_metre` * max(0, min_{t' < t} d_{t'} - d_t) over the true geodesic distances d_t to the goal, in metres.

    It is eq. 7's rule (`DenseNavTracker`) on the truth instead of the memory graph: only new minima pay, so walking
    away and back earns nothing twice, and the rewards of one goal sum to per_metre * (d at the goal's start - the
    smallest d reached). `start(d)` sets a new goal's starting distance; unreachable steps (inf) pay 0."""

    def __init__(self, per_metre: float = 1.0):
        self.per_metre = per_metre
        self._track = DenseNavTracker()

    def start(self, distance: float):
        self._track.reset()
        self._track(distance)

    def __call__(self, distance: float) -> float:
        return self.per_metre * self._track(distance)
