"""Stage 1: training and evaluating the reachability network R on random-walk frame pairs (paper section 3.1)."""

from __future__ import annotations

import math

import numpy as np
import torch
import torch.nn.functional as F

from agent.nets import ReachabilityNet


def sample_pairs(walk_len: int, n: int, k: int, gamma: int, rng: np.random.Generator) -> np.ndarray:
    """n balanced pairs from one walk of `walk_len` frames: rows (i, j, y) with y = 1 when |i - j| <= k and y = 0
    when |i - j| >= gamma * k; the order within each pair is random. Positives exclude i == j."""
    if walk_len <= gamma * k:
        raise ValueError(f"a walk of {walk_len} frames has no pair at least {gamma * k} steps apart")
    n_pos = n // 2
    n_neg = n - n_pos
    i = rng.integers(0, walk_len, n_pos)
    off = rng.integers(1, k + 1, n_pos) * rng.choice([-1, 1], n_pos)
    j = i + off
    j = np.where((j < 0) | (j >= walk_len), i - off, j)  # reflect at the ends of the walk
    pos = np.stack([i, j, np.ones(n_pos, np.int64)], 1)
    far = gamma * k
    a = rng.integers(0, walk_len - far, n_neg)
    b = a + far + (rng.random(n_neg) * (walk_len - far - a)).astype(np.int64)
    b = np.minimum(b, walk_len - 1)
    neg = np.stack([a, b, np.zeros(n_neg, np.int64)], 1)
    pairs = np.concatenate([pos, neg]).astype(np.int64)
    swap = rng.random(len(pairs)) < 0.5
    pairs[swap, 0], pairs[swap, 1] = pairs[swap, 1], pairs[swap, 0].copy()
    return pairs[rng.permutation(len(pairs))]


def stack_walk_pairs(walks: list[np.ndarray], per_walk: int, k: int, gamma: int,
                     rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Frames of several walks stacked [N, H, W, 3], and `per_walk` pairs from each walk indexing the stack."""
    pairs, off = [], 0
    for w in walks:
        p = sample_pairs(len(w), per_walk, k, gamma, rng)
        p[:, :2] += off
        pairs.append(p)
        off += len(w)
    return np.concatenate(walks), np.concatenate(pairs)


def roc_auc(scores, labels) -> float:
    """Area under the ROC curve as the Mann-Whitney statistic (ties count half)."""
    scores, labels = np.asarray(scores, float), np.asarray(labels).astype(bool)
    n_pos, n_neg = labels.sum(), (~labels).sum()
    if n_pos == 0 or n_neg == 0:
        return math.nan
    order = np.argsort(scores, kind="mergesort")
    ranks = np.empty(len(scores))
    s = scores[order]
    i = 0
    while i < len(s):  # average ranks over ties
        j = i
        while j + 1 < len(s) and s[j + 1] == s[i]:
            j += 1
        ranks[order[i:j + 1]] = (i + j) / 2 + 1
        i = j + 1
    return float((ranks[labels].sum() - n_pos * (n_pos + 1) / 2) / (n_pos * n_neg))


def bce_reachability_loss(logits: torch.Tensor, labels: torch.Tensor) -> torch.Tensor:
    """Logistic regression on the reachability label: mean of -y log sigma(z) - (1 - y) log(1 - sigma(z))."""
    return F.binary_cross_entropy_with_logits(logits, labels.float())


def train_rnet(net: ReachabilityNet, frames: np.ndarray, pairs: np.ndarray, cfg, rng: np.random.Generator,
               progress=None, start_epoch: int = 0, opt_state: dict | None = None,
               on_epoch=None) -> list[dict]:
    """SGD as the paper (lr, momentum, weight decay from cfg) for cfg.epochs epochs over `pairs` indexing `frames`.
    on_epoch(epoch, net, opt, stats) is called after each epoch (checkpoints). Returns per-epoch stats."""
    opt = torch.optim.SGD(net.parameters(), lr=cfg.lr, momentum=cfg.momentum, weight_decay=cfg.weight_decay)
    if opt_state is not None:
        opt.load_state_dict(opt_state)
    frames_t = torch.from_numpy(frames)
    history = []
    for epoch in range(start_epoch, cfg.epochs):
        net.train()
        order = rng.permutation(len(pairs))
        tot, correct, n = 0.0, 0, 0
        for b in range(0, len(order), cfg.batch):
            idx = pairs[order[b:b + cfg.batch]]
            if len(idx) < 2:
                continue
            xi, xj = frames_t[idx[:, 0]], frames_t[idx[:, 1]]
            y = torch.from_numpy(idx[:, 2])
            logits = net(xi, xj)
            loss = bce_reachability_loss(logits, y)
            opt.zero_grad(set_to_none=True)
            loss.backward()
            opt.step()
            tot += float(loss.detach()) * len(idx)
            correct += int(((logits > 0).long() == y).sum())
            n += len(idx)
            if progress is not None:
                progress.update(len(idx))
                progress.set_postfix(epoch=epoch + 1, loss=f"{tot / n:.3f}", acc=f"{correct / n:.3f}")
        stats = {"epoch": epoch + 1, "loss": tot / max(n, 1), "train_accuracy": correct / max(n, 1)}
        history.append(stats)
        if on_epoch is not None:
            on_epoch(epoch + 1, net, opt, stats)
    return history


@torch.no_grad()
def predict_pairs(net: ReachabilityNet, frames: np.ndarray, pairs: np.ndarray, batch: int = 256) -> np.ndarray:
    """R's probability for each (i, j) pair; g is computed once per distinct frame."""
    net.eval()
    used = np.unique(pairs[:, :2])
    feats = torch.zeros(len(frames), net.feat_dim)
    ft = torch.from_numpy(frames)
    for b in range(0, len(used), batch):
        sel = torch.from_numpy(used[b:b + batch])
        feats[sel] = net.embed(ft[sel])
    gi, gj = feats[torch.from_numpy(pairs[:, 0])], feats[torch.from_numpy(pairs[:, 1])]
    return torch.sigmoid(net.f(gi, gj)).numpy()


def pair_metrics(probs: np.ndarray, labels: np.ndarray) -> dict:
    return {"pair_accuracy": float(((probs > 0.5) == labels.astype(bool)).mean()), "roc_auc": roc_auc(probs, labels),
            "n_pairs": int(len(labels))}
