"""Stage rollouts as plain loops over an env (and, for the learned stages, an agent)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from selfnav.sim.geometry import AgentState


@dataclass
class Walk:
    obs: np.ndarray  # [T, H, W, 3] uint8
    actions: np.ndarray  # [T] int64: the action taken after each frame (the last is -1)
    states: list[AgentState]  # ground truth, for evaluation only
    poses: np.ndarray  # [T, 4] x, y, z, yaw


def random_walk(env, n_steps: int, rng: np.random.Generator, progress=None) -> Walk:
    """A uniform random-action walk from the entrance: n_steps frames (the stage-1 data)."""
    base = env.unwrapped
    obs, info = env.reset(seed=int(rng.integers(0, 2**31 - 1)))
    frames = np.zeros((n_steps, *obs.shape), np.uint8)
    poses = np.zeros((n_steps, 4))
    actions = np.full(n_steps, -1, np.int64)
    states = []
    for t in range(n_steps):
        frames[t] = obs
        poses[t] = info["pose"]
        states.append(base.state)
        if t + 1 < n_steps:
            a = int(rng.integers(0, 3))
            actions[t] = a
            obs, _, term, trunc, info = env.step(a)
            if term or trunc:  # a walk is one long episode: keep walking from where it stands
                raise RuntimeError("random walks need max_steps >= n_steps")
        if progress is not None:
            progress.update(1)
    return Walk(frames, actions, states, poses)
