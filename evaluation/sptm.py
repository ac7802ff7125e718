"""The SPTM baseline (Savinov et al. 2018, semi-parametric topological memory), adapted as in the paper's section 4:
random exploration in place of the human demonstration.

- Memory graph: every frame of the agent's random exploration trajectory is a node; temporal edges join consecutive
  frames; shortcut edges join frames R judges reachable (probability > `shortcut`, at least `min_gap` steps apart).
- Localisation: the node R finds most reachable from the current view (and from the goal view).
- Waypoint: along the shortest graph path to the goal node, the farthest of the next `lookahead` nodes that R still
  judges reachable (at least the next node).
- Locomotion: a network that, given the current view and the waypoint's view, predicts the action; trained on
  random-walk pairs (x_t, x_{t+k}), k <= k_max, labelled with the action taken at t.

R is the run's own reachability network (trained on random-walk pairs, which is SPTM's retrieval network).
"""

from __future__ import annotations

import os

import numpy as np
import torch
import torch.nn as nn
import torch.nn.functional as F
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import shortest_path

from selfnav.agent.config import Config
from selfnav.agent.nets import InferenceG, PolicyCNN, ReachabilityNet
from selfnav.learner.rnet_job import collect_walks
from selfnav.storage.atomic import atomic_save
from selfnav.storage.progress import progress_bar


class LocomotionNet(nn.Module):
    """Action logits from (current view, waypoint view): a shared policy-style CNN on each, then an MLP."""

    def __init__(self, height: int, width: int, hidden: int = 128):
        super().__init__()
        self.cnn = PolicyCNN(height, width)
        self.head = nn.Sequential(nn.Linear(2 * self.cnn.out_dim, hidden), nn.ReLU(), nn.Linear(hidden, 3))

    def forward(self, x, w):
        return self.head(torch.cat([self.cnn(x), self.cnn(w)], -1))


def locomotion_pairs(actions: np.ndarray, k_max: int, n: int, rng) -> np.ndarray:
    """(t, t + k, a_t) with 1 <= k <= k_max: the action taken at t towards a frame k steps later."""
    T = len(actions)
    t = rng.integers(0, T - k_max - 1, n)
    k = rng.integers(1, k_max + 1, n)
    return np.stack([t, t + k, actions[t]], 1)


def train_locomotion(walks, height: int, width: int, k_max: int = 5, pairs: int = 20_000, epochs: int = 2,
                     batch: int = 64, lr: float = 1e-3, seed: int = 0, progress=None) -> LocomotionNet:
    rng = np.random.default_rng(seed)
    torch.manual_seed(seed)
    net = LocomotionNet(height, width)
    opt = torch.optim.Adam(net.parameters(), lr=lr)
    data = []
    for w in walks:
        p = locomotion_pairs(w.actions[:-1], k_max, pairs // len(walks), rng)
        data.append((torch.from_numpy(w.obs), p))
    for _ in range(epochs):
        for obs, p in data:
            order = rng.permutation(len(p))
            for b in range(0, len(order), batch):
                idx = p[order[b:b + batch]]
                logits = net(obs[idx[:, 0]], obs[idx[:, 1]])
                loss = F.cross_entropy(logits, torch.from_numpy(idx[:, 2]))
                opt.zero_grad(set_to_none=True)
                loss.backward()
                opt.step()
                if progress is not None:
                    progress.update(len(idx))
    return net.eval()


def build_graph(probs: np.ndarray, shortcut: float, min_gap: int) -> csr_matrix:
    """Adjacency of the memory graph from pairwise reachability probs [N, N] (symmetrised)."""
    n = len(probs)
    adj = np.zeros((n, n), bool)
    idx = np.arange(n - 1)
    adj[idx, idx + 1] = adj[idx + 1, idx] = True
    gap = np.abs(np.arange(n)[:, None] - np.arange(n)[None, :]) >= min_gap
    sc = (np.minimum(probs, probs.T) > shortcut) & gap
    return csr_matrix(adj | sc)


class SPTMAgent:
    name = "sptm"

    def __init__(self, rnet: ReachabilityNet, loco: LocomotionNet, shortcut: float = 0.95, min_gap: int = 10,
                 lookahead: int = 5, reach: float = 0.5, seed: int = 0, inference_g: bool = True):
        self.rnet, self.loco = rnet.eval(), loco.eval()
        self.g = InferenceG(self.rnet, inference_g)
        self.shortcut, self.min_gap, self.lookahead, self.reach = shortcut, min_gap, lookahead, reach
        self.rng = np.random.default_rng(seed)
        self.reset()

    def reset(self):
        self.frames, self.feats = [], []
        self.keys = None
        self.goal_view, self.dist_to_goal, self.pred = None, None, None

    @torch.no_grad()
    def _probs(self, g: torch.Tensor, keys: torch.Tensor) -> np.ndarray:
        return torch.sigmoid(self.rnet.logits_from_keys(self.rnet.query_key(g[None]), keys)).numpy()

    @torch.no_grad()
    def _build(self):
        feats = torch.stack(self.feats)
        self.keys = self.rnet.memory_key(feats)
        q = self.rnet.query_key(feats)
        probs = np.stack([torch.sigmoid(self.rnet.logits_from_keys(q[i:i + 1], self.keys)).numpy()
                          for i in range(len(feats))])
        self.graph = build_graph(probs, self.shortcut, self.min_gap)

    @torch.no_grad()
    def act(self, obs, t, goal_view=None) -> int:
        g = self.g(torch.from_numpy(np.ascontiguousarray(obs))[None])[0]
        if goal_view is None:  # the random exploration that builds the memory
            self.frames.append(obs.copy())
            self.feats.append(g)
            return int(self.rng.integers(0, 3))
        if self.keys is None:
            self._build()
        if self.goal_view is None or not np.array_equal(goal_view, self.goal_view):
            self.goal_view = goal_view.copy()
            gg = self.g(torch.from_numpy(np.ascontiguousarray(goal_view))[None])[0]
            goal_node = int(np.argmax(self._probs(gg, self.keys)))
            d, pred = shortest_path(self.graph, unweighted=True, indices=goal_node, return_predecessors=True)
            self.dist_to_goal, self.pred, self.goal_node = d, pred, goal_node
        p = self._probs(g, self.keys)
        here = int(np.argmax(p))
        path = [here]  # follow predecessors (pointing towards the goal) from here
        while path[-1] != self.goal_node and len(path) <= self.lookahead and self.pred[path[-1]] >= 0:
            path.append(int(self.pred[path[-1]]))
        if not np.isfinite(self.dist_to_goal[here]):
            waypoint = self.goal_view  # disconnected: head for the goal itself
        else:
            ahead = [n for n in path[1:] if p[n] > self.reach]
            nxt = ahead[-1] if ahead else (path[1] if len(path) > 1 else path[0])
            waypoint = self.frames[nxt]
        x = torch.from_numpy(np.ascontiguousarray(obs))[None]
        w = torch.from_numpy(np.ascontiguousarray(waypoint))[None]
        # sampled, not argmax: on random-walk labels (2/3 turns) the argmax flips between left and right in place
        probs = torch.softmax(self.loco(x, w)[0], -1).numpy().astype(np.float64)
        return int(self.rng.choice(3, p=probs / probs.sum()))


def train_sptm_job(house, cfg, rnet_checkpoint: str, out: str, seed: int = 0, quiet: bool = True) -> str:
    """Locomotion network on random walks of the stage-1 size; saves out/sptm.pt (R is copied from the run). Seed 0
    walks with the walk seed single-seed reproductions used (777); seed s with 777 + 1009 s."""
    path = os.path.join(out, "sptm.pt")
    if os.path.exists(path):
        return path
    os.makedirs(out, exist_ok=True)
    r = cfg.rnet
    _, walks = collect_walks(house, cfg, r.n_walks, r.walk_len, seed=777 + 1009 * seed, quiet=quiet)
    n_pairs = r.n_walks * r.pairs_per_walk // 2
    with progress_bar(total=n_pairs * 2, desc="SPTM locomotion", unit="pair", disable=quiet) as bar:
        loco = train_locomotion(walks, cfg.env.height, cfg.env.width, k_max=r.k, pairs=n_pairs, epochs=2,
                                progress=bar)
    ck = torch.load(rnet_checkpoint, weights_only=True, map_location="cpu")
    atomic_save({"locomotion": loco.state_dict(), "rnet": ck["models"]["rnet"], "config": cfg.to_dict()}, path)
    return path


def load_sptm(path: str, seed: int = 0) -> SPTMAgent:
    ck = torch.load(path, weights_only=True, map_location="cpu")
    cfg = Config.from_dict(ck["config"])
    rnet = ReachabilityNet(cfg.rnet.g_width, cfg.rnet.f_hidden)
    rnet.load_state_dict(ck["rnet"])
    loco = LocomotionNet(cfg.env.height, cfg.env.width)
    loco.load_state_dict(ck["locomotion"])
    return SPTMAgent(rnet, loco, seed=seed, inference_g=cfg.runtime.inference_g)
