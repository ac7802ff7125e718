"""The paper's evaluation protocol (section 4): exploration coverage, and image-goal navigation with goal switching.

Navigation: from the entrance, `explore_steps` exploration steps fill the memory, then a navigation episode of
`nav_steps` steps; as soon as a goal is reached (true geodesic distance <= 1 m) the next goal of the set is given.
When an episode ends, the goal in progress counts as failed and the next episode starts again from the entrance
with the next goal, until every goal of the set has been tried once.
"""

from __future__ import annotations

import math

import numpy as np

from selfnav.evaluation.metrics import breakdown, goal_columns, spl, success_rate
from selfnav.sim.evalset import EvalSet
from selfnav.sim.geometry import Coverage

SUCCESS_RADIUS = 1.0


def explore_episode(env, agent, steps: int, seed: int = 0) -> tuple[float, list]:
    """One exploration episode from the entrance: coverage in m^2 (1 m cells per inferred floor) and the path."""
    base = env.unwrapped
    obs, _ = env.reset(seed=seed)
    agent.reset()
    cov = Coverage(base.geometry)
    cov.visit(base.state)
    path = [(base.state.x, base.state.y)]
    for t in range(steps):
        obs, *_ = env.step(agent.act(obs, t))
        cov.visit(base.state)
        path.append((base.state.x, base.state.y))
    return cov.m2, path


class Observers:
    """Several observers of navigation_eval as one (each bound with (env, eval_set) first, as evaluate does)."""

    def __init__(self, *observers):
        self.observers = [o for o in observers if o is not None]

    def __call__(self, env, eval_set) -> "Observers":
        self.observers = [o(env, eval_set) for o in self.observers]
        return self

    def episode(self, k, env):
        for o in self.observers:
            o.episode(k, env)

    def step(self, t, obs, env, goal, action=None):
        for o in self.observers:
            o.step(t, obs, env, goal, action)

    def goal_done(self, record, goal_state):
        for o in self.observers:
            o.goal_done(record, goal_state)


def pursue_goal(env, agent, obs, t: int, goal, view, max_steps: int, on_step=None) -> tuple:
    """One goal of the protocol: the agent acts towards `view` (seen at state `goal`) until it is within
    SUCCESS_RADIUS of the goal (true geodesic distance) or has taken max_steps steps. on_step(t, obs, action), if
    given, is told of each step. Returns (obs, t, {"success", "shortest_m" (from where the goal was given),
    "walked_m", "steps"})."""
    base = env.unwrapped
    geo = base.geometry
    field = geo.distance_field(geo.state_node(goal))
    dist = lambda: float(field[geo.state_node(base.state)])  # noqa: E731
    start_d = dist()
    walked, used = 0.0, 0
    reached = start_d <= SUCCESS_RADIUS
    while not reached and used < max_steps:
        x0, y0 = base.state.x, base.state.y
        action = agent.act(obs, t, view)
        obs, *_ = env.step(action)
        t += 1
        used += 1
        walked += math.hypot(base.state.x - x0, base.state.y - y0)
        reached = dist() <= SUCCESS_RADIUS
        if on_step is not None:
            on_step(t, obs, action)
    return obs, t, {"success": bool(reached), "shortest_m": start_d, "walked_m": walked, "steps": used}


def navigation_eval(env, agent, evalset: EvalSet, explore_steps: int, nav_steps: int, seed: int = 0,
                    progress=None, observer=None) -> dict:
    """The protocol above over every goal of `evalset`. observer (optional, e.g. a Rerun recording) is told of
    every episode start `episode(k, env)`, every step `step(t, obs, env, goal_index, action)` (goal_index None while
    exploring; env the unwrapped env, for ground truth) and every finished goal `goal_done(record, goal_state)`."""
    base = env.unwrapped
    records = []
    g = 0
    episode = 0
    while g < len(evalset):
        obs, _ = env.reset(seed=seed + episode)
        agent.reset()
        if observer is not None:
            observer.episode(episode, base)
        t = 0
        for _ in range(explore_steps):
            action = agent.act(obs, t)
            obs, *_ = env.step(action)
            t += 1
            if observer is not None:
                observer.step(t, obs, base, None, action)
        steps_left = nav_steps
        while steps_left > 0 and g < len(evalset):
            goal, view = evalset.states[g], evalset.views[g]
            on_step = None if observer is None else (lambda t, obs, a, g=g: observer.step(t, obs, base, g, a))
            obs, t, trial = pursue_goal(env, agent, obs, t, goal, view, steps_left, on_step)
            steps_left -= trial["steps"]
            records.append({"goal": g, "episode": episode, **trial,
                            "from_entrance_m": float(evalset.start_distance[g])})
            if observer is not None:
                observer.goal_done(records[-1], goal)
            g += 1
            if progress is not None:
                progress.update(1)
        episode += 1
    s, l, d = goal_columns(records)
    return {"n_goals": len(records), "success": success_rate(s), "spl": spl(s, l, d),
            "breakdown": breakdown(s, l, d), "episodes": episode, "goals": records,
            "mean_shortest_m": float(np.mean(l))}
