"""The Scene Memory Buffer (SMB), novelty, and the memory graph G_t (paper sections 3.2 and 3.3).

The SMB stores, per entry, the g-feature (for the policies' attention), the memory-side key of f's first layer
(computed once at insertion, so novelty is one batched MLP pass over the whole memory), the view itself (navigation
goals are images) and its insertion step. It resets per episode and only grows within one, so a trajectory can carry
its final memory once and mask, per step, the entries inserted later.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np
import torch

from selfnav.agent.device import model_device
from selfnav.agent.nets import ReachabilityNet


VIEW_BLOCK_FLOATS = 1 << 22
"""view_goal_candidates localises views against every entry in passes of at most this many floats of R's input
(the paper's 2000 steps against 1000 entries of 512 would be 4 GB in one)."""


@dataclass
class MemoryStep:
    novelty: float
    """s(x_t, M_{t-1}) = max_m R(x_t, m); 0 for an empty memory."""
    inserted: bool
    full: bool
    """The memory was full, so a novel view could not enter."""
    closest: int
    """p_t: the entry closest to x_t after the update (x_t itself when inserted)."""


class MemoryGraph:
    """G_t: a directed graph over SMB entries; an edge (p_{t-1}, p_t) each time the closest entry changes."""

    def __init__(self):
        self.out: list[set[int]] = []
        self.version = 0
        self._dist_cache: tuple[int, int, np.ndarray] | None = None

    def reset(self):
        self.out = []
        self.version = 0
        self._dist_cache = None

    def add_node(self) -> int:
        self.out.append(set())
        self.version += 1
        return len(self.out) - 1

    def add_edge(self, a: int, b: int):
        if b not in self.out[a]:
            self.out[a].add(b)
            self.version += 1

    def edges(self) -> list[tuple[int, int]]:
        return [(a, b) for a, nb in enumerate(self.out) for b in sorted(nb)]

    def distances_to(self, goal: int) -> np.ndarray:
        """Shortest-path lengths (edges) from every node to `goal` along directed edges (inf if none): one
        reverse BFS, cached until the graph changes."""
        if self._dist_cache and self._dist_cache[0] == goal and self._dist_cache[1] == self.version:
            return self._dist_cache[2]
        n = len(self.out)
        rev: list[list[int]] = [[] for _ in range(n)]
        for a, nb in enumerate(self.out):
            for b in nb:
                rev[b].append(a)
        dist = np.full(n, np.inf)
        dist[goal] = 0
        q = deque([goal])
        while q:
            v = q.popleft()
            for u in rev[v]:
                if dist[u] == np.inf:
                    dist[u] = dist[v] + 1
                    q.append(u)
        self._dist_cache = (goal, self.version, dist)
        return dist

    def distances_from(self, src: int) -> np.ndarray:
        """Shortest-path lengths (edges) from `src` to every node along directed edges (inf if none)."""
        dist = np.full(len(self.out), np.inf)
        dist[src] = 0
        q = deque([src])
        while q:
            v = q.popleft()
            for u in self.out[v]:
                if dist[u] == np.inf:
                    dist[u] = dist[v] + 1
                    q.append(u)
        return dist

    def shortest_path_length(self, src: int, goal: int) -> float:
        """l_t: the length of the shortest directed path from src to goal (inf when there is none)."""
        return float(self.distances_to(goal)[src])

    def next_on_path(self, src: int | None, goal: int, ahead: int = 1) -> int | None:
        """The node `ahead` edges along a shortest directed path from src to goal (the goal itself when it is
        nearer; the lowest-numbered node where paths tie), or None when there is no path (or no src). src == goal
        gives the goal."""
        if src is None:
            return None
        dist = self.distances_to(goal)
        if not np.isfinite(dist[src]):
            return None
        node = src
        for _ in range(ahead):
            if node == goal:
                break
            node = min(u for u in self.out[node] if dist[u] == dist[node] - 1)
        return node


class SceneMemory:
    """The SMB of one episode, with its graph. Its tensors live on `rnet`'s device; `rnet` is used in eval mode,
    without gradients."""

    def __init__(self, rnet: ReachabilityNet, tau: float, capacity: int, obs_shape: tuple[int, int, int]):
        self.rnet, self.tau, self.capacity = rnet, tau, capacity
        d, hidden = rnet.feat_dim, rnet.f_b.out_features
        dev = model_device(rnet)
        self.feats = torch.zeros(capacity, d, device=dev)
        self.keys = torch.zeros(capacity, hidden, device=dev)
        self.obs = np.zeros((capacity, *obs_shape), np.uint8)
        self.steps = np.full(capacity, -1, np.int64)
        self.size = 0
        self.graph = MemoryGraph()
        self.prev_closest: int | None = None

    def reset(self):
        self.size = 0
        self.steps[:] = -1
        self.graph.reset()
        self.prev_closest = None

    @torch.no_grad()
    def reach_probs(self, g_x: torch.Tensor) -> torch.Tensor:
        """R(x_t, m) for every entry m, in one batched call: g_x [D] -> [J]."""
        if self.size == 0:
            return torch.zeros(0, device=self.feats.device)
        q = self.rnet.query_key(g_x[None])  # [1, H]
        return torch.sigmoid(self.rnet.logits_from_keys(q, self.keys[: self.size]))  # [J]

    @torch.no_grad()
    def localise(self, g_x: torch.Tensor) -> int | None:
        """The entry R finds most reachable from the view with feature g_x (argmax_m R(x, m)); None while empty."""
        return int(self.reach_probs(g_x).argmax()) if self.size else None

    def waypoint(self, goal: int, ahead: int) -> int | None:
        """The entry `ahead` memory-graph edges along the shortest path from the agent's localisation p_t to entry
        `goal` (the goal itself when nearer); None when the graph has no such path."""
        return self.graph.next_on_path(self.prev_closest, goal, ahead)

    def stand_in(self, goal: int, ahead: int) -> int | None:
        """The entry whose view a policy heading for entry `goal` through waypoints is shown instead of the goal's
        (policy.waypoint_ahead): the waypoint when it is another entry; None when the goal's own view is shown (the
        goal is nearer than `ahead` edges, or the graph has no path to it)."""
        node = self.waypoint(goal, ahead)
        return None if node == goal else node

    @torch.no_grad()
    def goal_candidates(self, g_x: torch.Tensor, tau: float, within: float | None = None) -> np.ndarray:
        """The entries a navigation goal is drawn from (uniformly), standing at the view with feature g_x: those it
        is not already at, R(x_t, m) < tau; with `within`, first those of them at most that many graph edges from
        the agent's localisation p_{t-1} (a curriculum), while any is. Every entry when none is far."""
        far = np.flatnonzero(self.reach_probs(g_x).cpu().numpy() < tau)
        if within is not None and self.prev_closest is not None:
            near = self.graph.distances_from(self.prev_closest)[far] <= within
            far = far[near] if near.any() else far
        return far if len(far) else np.arange(self.size)

    @torch.no_grad()
    def view_goal_candidates(self, g_x: torch.Tensor, feats: torch.Tensor, tau: float,
                             within: float | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Goals drawn from views that need not be SMB entries (stages.nav_goals = walked), standing at the view
        with feature g_x: of the views with features `feats` [N, D], those it is not already at, R(x_t, v) < tau
        (every view when none is far); with `within`, first those whose entry is at most that many graph edges from
        the agent's localisation p_{t-1}, while any is. Returns the candidates' indices and, for every view, the
        entry R localises it at (argmax_m R(v, m), the node its dense reward heads for; -1 while the SMB is
        empty)."""
        q = self.rnet.query_key(g_x[None])  # [1, H]
        far = np.flatnonzero(torch.sigmoid(self.rnet.logits_from_keys(q, self.rnet.memory_key(feats))).cpu().numpy()
                             < tau)
        if not len(far):
            far = np.arange(len(feats))
        if not self.size:
            return far, np.full(len(feats), -1, np.int64)
        q_views, keys = self.rnet.query_key(feats), self.keys[: self.size]
        block = max(1, VIEW_BLOCK_FLOATS // (self.size * keys.shape[-1]))  # views per pass of R's f
        nodes = np.concatenate([self.rnet.logits_from_keys(q_views[b:b + block, None], keys[None]).argmax(dim=1)
                                .cpu().numpy() for b in range(0, len(feats), block)]).astype(np.int64)  # [N]
        if within is not None and self.prev_closest is not None:
            near = self.graph.distances_from(self.prev_closest)[nodes[far]] <= within
            far = far[near] if near.any() else far
        return far, nodes

    @torch.no_grad()
    def step(self, g_x: torch.Tensor, obs: np.ndarray, t: int) -> MemoryStep:
        """The SMB update rule (eq. 1) and the graph update, for the view x_t with feature g_x at step t."""
        probs = self.reach_probs(g_x)
        novelty = float(probs.max()) if len(probs) else 0.0
        full = self.size >= self.capacity
        inserted = novelty < self.tau and not full
        if inserted:
            j = self.size
            self.feats[j] = g_x
            self.keys[j] = self.rnet.memory_key(g_x[None])[0]
            self.obs[j] = obs
            self.steps[j] = t
            self.size += 1
            self.graph.add_node()
            closest = j
        else:
            closest = int(probs.argmax())
        if self.prev_closest is not None and closest != self.prev_closest:
            self.graph.add_edge(self.prev_closest, closest)
        self.prev_closest = closest
        return MemoryStep(novelty, inserted, full and novelty < self.tau, closest)

    def export(self) -> tuple[np.ndarray, np.ndarray]:
        """The episode's memory for the learner: features [J, D] float32 and insertion steps [J] int64."""
        return self.feats[: self.size].cpu().numpy().copy(), self.steps[: self.size].copy()


def memory_batch(memories: list[SceneMemory]) -> tuple[torch.Tensor, torch.Tensor]:
    """Several SMBs as one padded batch for the policies: features [E, J, D] and insertion steps [E, J] (-1 pads)."""
    J = max(1, max(m.size for m in memories))
    D = memories[0].feats.shape[1]
    dev = memories[0].feats.device
    mem = torch.zeros(len(memories), J, D, device=dev)
    mem_step = torch.full((len(memories), J), -1, dtype=torch.long, device=dev)
    for i, m in enumerate(memories):
        mem[i, : m.size] = m.feats[: m.size]
        mem_step[i, : m.size] = torch.from_numpy(m.steps[: m.size]).to(dev)
    return mem, mem_step
