"""Agents under evaluation, one interface: reset() at the start of an episode, act(obs, t, goal_view) -> action.

The agent sees RGB only: its observation and, when navigating, the goal's view. Ground truth stays in the
evaluation protocol.
"""

from __future__ import annotations

import json
import os

import numpy as np
import torch

from selfnav.agent.config import Config
from selfnav.agent.memory import SceneMemory
from selfnav.agent.models import build_models
from selfnav.agent.nets import takes_g
from selfnav.agent.step import AgentStep


class RandomAgent:
    """Uniformly random actions (the paper's Random baseline)."""

    name = "random"

    def __init__(self, seed: int = 0):
        self.rng = np.random.default_rng(seed)

    def reset(self):
        pass

    def act(self, obs, t, goal_view=None) -> int:
        return int(self.rng.integers(0, 3))


class PolicyAgent:
    """Our agent (or a baseline trained by the same pipeline): g and the SMB updated at every step, the
    exploration policy without a goal and the navigation policy with one."""

    def __init__(self, models: dict, cfg: Config, seed: int = 0, greedy: bool = False, name: str = "ours",
                 goal_blind: bool = False):
        self.models, self.cfg, self.greedy, self.name = models, cfg, greedy, name
        # goal_blind: navigate with the exploration policy, never shown the goal (a reference for how much of a
        # score comes from moving as the explorer does rather than from the goal)
        self.goal_blind = goal_blind
        for m in models.values():
            m.eval()
        self.step = AgentStep(models, cfg, 1)
        self._goal = None  # (goal view, its g, the SMB entry R localises it at) of the current goal
        self.gen = torch.Generator().manual_seed(seed)

    @staticmethod
    def from_run(run: str, seed: int = 0, checkpoint: str | None = None, goal_blind: bool = False,
                 greedy: bool = False) -> "PolicyAgent":
        path = checkpoint or os.path.join(run, "checkpoints", "final.pt")
        if not os.path.exists(path):
            raise FileNotFoundError(f"{run}: no {os.path.relpath(path, run)}; has the run finished?")
        ck = torch.load(path, weights_only=True, map_location="cpu")
        cfg = Config.from_dict(ck["config"])
        models = build_models(cfg)
        for k, m in models.items():
            m.load_state_dict(ck["models"][k])
        return PolicyAgent(models, cfg, seed, greedy=greedy, name="goal_blind" if goal_blind else "ours",
                           goal_blind=goal_blind)

    @property
    def memory(self) -> SceneMemory:
        return self.step.memories[0]

    def reset(self):
        self.step.reset(0)
        self._goal = None  # its SMB entry was of the memory just cleared

    @torch.no_grad()
    def act(self, obs, t, goal_view=None) -> int:
        self.step.observe([obs], [t])
        if self.goal_blind:
            goal_view = None
        goals = goal_feats = None
        if goal_view is not None:
            sees_g, ahead = takes_g(self.models["navigate"]), self.cfg.policy.waypoint_ahead
            if (sees_g or ahead) and (self._goal is None or self._goal[0] is not goal_view):  # once per goal
                g = self.step.embed([goal_view])
                self._goal = (goal_view, g, self.memory.localise(g[0]) if ahead else None)
            goals, goal_feats = [goal_view], self._goal[1] if sees_g else None
            node = None if not ahead or self._goal[2] is None else self.memory.stand_in(self._goal[2], ahead)
            if node is not None:  # policy.waypoint_ahead: heading for a waypoint of the memory graph
                goals = [self.memory.obs[node]]
                goal_feats = self.memory.feats[node][None] if sees_g else None
        logits, _ = self.step.policy("navigate" if goal_view is not None else "explore", [obs], [t], goals,
                                     goal_feats)
        if self.greedy:
            return int(logits[0].argmax())
        return int(torch.multinomial(torch.softmax(logits[0], -1), 1, generator=self.gen))


def run_house(run: str):
    with open(os.path.join(run, "house.json")) as f:
        return json.load(f)["house"]
