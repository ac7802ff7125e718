"""One batched agent step, the same for the actor (several envs in lockstep), the evaluation agents and the
dashboards' episodes (paper sections 3.2 and 3.3).

For env i at step t: `observe` embeds the view, g(x_t), and applies the SMB update rule (eq. 1) with the memory
graph G_t; `policy` runs a policy (eqs. 2-4 without a goal, 7-9 with one) on x_t and the memory, in which the SMB
Transformer masks the entries inserted at t or later, so it attends to M_{t-1}. Sampling an action from the logits
is the caller's: the actor and the evaluation draw from different generators.
"""

from __future__ import annotations

from collections import deque

import numpy as np
import torch

from selfnav.agent.config import Config
from selfnav.agent.device import model_device
from selfnav.agent.memory import MemoryStep, SceneMemory, memory_batch
from selfnav.agent.nets import InferenceG, takes_g


class AgentStep:
    """The agent's state of n envs (one SMB each, and g of each env's latest view) and its batched step. It runs on
    the models' device (views go there; logits and values come back on the CPU); g and the SMBs stay there."""

    def __init__(self, models: dict, cfg: Config, n_envs: int):
        self.models = models
        self.device = model_device(models["rnet"])
        self.g_net = InferenceG(models["rnet"], cfg.runtime.inference_g)
        """g as this agent runs it: the optimised copy on the CPU (runtime.inference_g), eager g elsewhere."""
        e, m = cfg.env, cfg.memory
        self.memories = [SceneMemory(models["rnet"], m.tau, m.capacity, (e.height, e.width, 3)) for _ in range(n_envs)]
        self.g: list[torch.Tensor | None] = [None] * n_envs
        """g(x_t) of each env's latest observed view; None until the episode's first view is observed."""
        k = cfg.policy.recent_views
        self.recent: list[deque] = [deque(maxlen=max(k, 1)) for _ in range(n_envs)]
        """Per env, (policy name, t, g(x_t)) of the last steps a policy acted at, for a policy that attends to its
        recent views (policy.recent_views): only the current policy's own steps count, as in its PPO batch."""

    def reset(self, i: int) -> None:
        """A new episode in env i: an empty SMB (it resets per episode) and no view yet."""
        self.memories[i].reset()
        self.g[i] = None
        self.recent[i].clear()

    @torch.no_grad()
    def observe(self, views: list[np.ndarray], t: list[int], envs: list[int] | None = None) -> list[MemoryStep]:
        """g of each view x_t, in one batched pass, then the SMB update of its env at step t. envs: the envs the
        views belong to (default all, in order)."""
        envs = list(range(len(views))) if envs is None else envs
        g = self.g_net(self._to(views))  # [E, H, W, 3] -> [E, D]
        steps = []
        for k, i in enumerate(envs):
            self.g[i] = g[k]
            steps.append(self.memories[i].step(g[k], views[k], t[k]))
        return steps

    @torch.no_grad()
    def embed(self, views: list[np.ndarray]) -> torch.Tensor:
        """g of views that are not observations (goal views): [N, H, W, 3] -> [N, D]."""
        return self.g_net(self._to(views))

    @torch.no_grad()
    def policy(self, name: str, views: list[np.ndarray], t: list[int], goals: list[np.ndarray] | None = None,
               goal_feats: torch.Tensor | None = None) -> tuple[torch.Tensor, torch.Tensor]:
        """Policy `name` ("explore" or "navigate") on every env's view x_t at step t (observed last) and its
        memory (padded), with the goal views when navigating: logits [E, A] and values [E]. A policy that sees g
        gets g(x_t) from the observation and g(x*) from goal_feats [E, D] (embedded here when not given)."""
        obs = self._to(views)[:, None]  # [E, 1, H, W, 3]: one step per env
        steps = torch.tensor(t, dtype=torch.long, device=self.device)[:, None]  # [E, 1]
        mem, mem_step = memory_batch(self.memories)
        goal = None if goals is None else self._to(goals)[:, None]  # [E, 1, H, W, 3]
        policy, feat, goal_feat = self.models[name], None, None
        if takes_g(policy):
            feat = torch.stack(self.g)[:, None]  # [E, 1, D]
            if goals is not None:
                goal_feat = (self.embed(goals) if goal_feats is None else goal_feats)[:, None]
        recent, recent_step = self._recent(name, t) if getattr(policy, "recent_views", 0) else (None, None)
        logits, values = policy(obs, steps, mem, mem_step, goal, feat, goal_feat, None, recent, recent_step)
        return logits[:, 0].cpu(), values[:, 0].cpu()

    def _recent(self, name: str, t: list[int]) -> tuple[torch.Tensor, torch.Tensor]:
        """The recent views policy `name` attends to at steps t, then step t recorded as one of them: g [E, K, D]
        and steps [E, K] (-1 pads). A step of another policy (the exploration phase before navigation) starts the
        record afresh, so the views are those of the policy's own steps, as the learner's batch holds them."""
        for i, buf in enumerate(self.recent):
            if buf and (buf[-1][0] != name or buf[-1][1] > t[i]):  # another policy, or a new episode's steps
                buf.clear()
            elif buf and buf[-1][1] == t[i]:  # the same step scored again: it is not a past view of itself
                buf.pop()
        K = max(1, max(len(b) for b in self.recent))
        D = self.g[0].shape[-1]
        g = torch.zeros(len(self.recent), K, D, device=self.device)
        steps = torch.full((len(self.recent), K), -1, dtype=torch.long, device=self.device)
        for i, buf in enumerate(self.recent):
            if buf:  # one copy per env, not one per view
                g[i, :len(buf)] = torch.stack([gi for _, _, gi in buf])
                steps[i, :len(buf)] = torch.tensor([s for _, s, _ in buf], device=self.device)
            buf.append((name, t[i], self.g[i]))
        return g, steps

    def _to(self, views: list[np.ndarray]) -> torch.Tensor:
        return torch.from_numpy(np.stack(views)).to(self.device)
