"""Stage 1: training and evaluating the reachability network R on random-walk frame pairs (paper section 3.1)."""

from __future__ import annotations

import math

import numpy as np
import torch
import torch.nn.functional as F

from selfnav.agent.device import model_device
from selfnav.agent.nets import ReachabilityNet


class TrainingStopped(Exception):
    """R's training stopped between two SGD steps because its should_stop() said so (a SIGTERM to the learner);
    the weights are as that step left them."""


def _check_stop(should_stop, epoch: int) -> None:
    if should_stop is not None and should_stop():
        raise TrainingStopped(f"stopped in epoch {epoch + 1}")


def rnet_lr(cfg, step: int, total_steps: int) -> float:
    """R's learning rate at SGD step `step` (0-based) of `total_steps`: cfg.lr ("constant", the paper), or half a
    cosine from cfg.lr at step 0 towards 0 after the last step ("cosine"). A function of the step alone, so a run
    resumed at an epoch boundary goes on with the same rates."""
    if cfg.lr_schedule == "constant":
        return cfg.lr
    if cfg.lr_schedule == "cosine":
        return 0.5 * cfg.lr * (1.0 + math.cos(math.pi * min(step, total_steps) / max(total_steps, 1)))
    raise ValueError(f"rnet.lr_schedule must be 'constant' or 'cosine', got {cfg.lr_schedule!r}")


def _set_lr(opt: torch.optim.Optimizer, lr: float) -> None:
    for group in opt.param_groups:
        group["lr"] = lr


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


def group_batch(walk_lens: list[int], groups: int, per_group: int, k: int, rng: np.random.Generator,
                walks_per_batch: int | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One in-batch sample for stage 1: `groups` anchors drawn uniformly over the frames of `walks_per_batch` walks
    (drawn in proportion to their length; default all), each with per_group - 1 distinct partners within k steps of
    it. Pairs across walks carry no label, so a few walks per batch give many labelled negatives. Returns (walk id,
    time, flat index into the stacked walks) of the groups * per_group frames; `pair_labels` labels their pairs."""
    if per_group - 1 > 2 * k:
        raise ValueError(f"a group of {per_group} frames cannot fit within k={k} steps of its anchor")
    lens = np.asarray(walk_lens, np.int64)
    if lens.min() < per_group:
        raise ValueError(f"a walk of {lens.min()} frames cannot hold a group of {per_group}")
    starts = np.concatenate([[0], np.cumsum(lens)[:-1]])
    chosen = np.arange(len(lens))
    if walks_per_batch is not None and walks_per_batch < len(lens):
        chosen = rng.choice(len(lens), walks_per_batch, replace=False, p=lens / lens.sum())
    ends = np.cumsum(lens[chosen])
    flat = rng.integers(0, ends[-1], groups)  # uniform over the chosen walks' frames
    pick = np.searchsorted(ends, flat, side="right")
    walk = chosen[pick]
    t0 = flat - (ends - lens[chosen])[pick]
    offs = np.array([o for o in range(-k, k + 1) if o != 0])
    rows = []
    for w, a in zip(walk, t0):  # partners inside the walk, distinct
        ok = offs[(a + offs >= 0) & (a + offs < lens[w])]
        if len(ok) < per_group - 1:
            raise ValueError(f"a walk of {lens[w]} frames has no {per_group - 1} frames within k={k} of step {a}")
        rows.append(np.concatenate([[a], a + rng.choice(ok, per_group - 1, replace=False)]))
    walk = np.repeat(walk, per_group)
    t = np.concatenate(rows)
    return walk, t, starts[walk] + t


def pair_labels(walk: np.ndarray, t: np.ndarray, k: int, gamma: int) -> np.ndarray:
    """Labels of every ordered pair of a frame set: 1 if the same walk and 1 <= |t_i - t_j| <= k, 0 if the same walk
    and |t_i - t_j| >= gamma * k, -1 (no label: frames of different walks, or in between) otherwise."""
    same = walk[:, None] == walk[None, :]
    dt = np.abs(t[:, None] - t[None, :])
    lab = np.full(dt.shape, -1, np.int64)
    lab[same & (dt >= 1) & (dt <= k)] = 1
    lab[same & (dt >= gamma * k)] = 0
    return lab


def balanced_pair_loss(logits: torch.Tensor, labels: torch.Tensor) -> torch.Tensor:
    """Logistic loss over the labelled entries (labels 0/1, -1 ignored), positives and negatives weighted equally, as
    the balanced pairs of the paper's sampler."""
    pos, neg = labels == 1, labels == 0
    terms = F.binary_cross_entropy_with_logits(logits, labels.clamp(min=0).float(), reduction="none")
    parts = [terms[m].mean() for m in (pos, neg) if bool(m.any())]
    return sum(parts) / len(parts)


def augment_frames(x: torch.Tensor, shift: int, gen: torch.Generator) -> torch.Tensor:
    """Training-time augmentation of uint8 frames [B, H, W, 3]: a random translation of up to `shift` pixels (edges
    replicated) and a random brightness scale in [0.8, 1.2] per frame. Returns uint8 frames of the same shape."""
    if shift <= 0:
        return x
    B, H, W, _ = x.shape
    xf = F.pad(x.permute(0, 3, 1, 2).float(), (shift,) * 4, mode="replicate")
    dy = torch.randint(0, 2 * shift + 1, (B,), generator=gen)
    dx = torch.randint(0, 2 * shift + 1, (B,), generator=gen)
    rows = (dy[:, None] + torch.arange(H)[None, :])[:, None, :, None].expand(B, 3, H, W + 2 * shift)
    xf = xf.gather(2, rows)
    cols = (dx[:, None] + torch.arange(W)[None, :])[:, None, None, :].expand(B, 3, H, W)
    xf = xf.gather(3, cols)
    xf = xf * (0.8 + 0.4 * torch.rand(B, 1, 1, 1, generator=gen))
    return xf.clamp_(0, 255).round_().to(torch.uint8).permute(0, 2, 3, 1).contiguous()


def group_steps(cfg, walk_lens: list[int]) -> tuple[int, int]:
    """(groups per step, steps per epoch) of the "groups" sampler: an epoch embeds as many frames as the walks hold."""
    groups = max(2, cfg.batch // cfg.group_size)
    return groups, max(1, sum(walk_lens) // (groups * cfg.group_size))


def train_rnet_groups(net: ReachabilityNet, walks: list[np.ndarray], cfg, rng: np.random.Generator,
                      progress=None, start_epoch: int = 0, opt_state: dict | None = None,
                      on_epoch=None, should_stop=None) -> list[dict]:
    """Stage 1 with in-batch pairs (cfg.sampler == "groups"): each SGD step embeds cfg.batch frames (groups of
    cfg.group_size within k steps of an anchor) once with g and scores every labelled pair among them with f. The
    labels are the paper's; one g pass yields many pairs, so a CPU budget sees far more pairs. An epoch is as many
    frames as the walks hold. Returns per-epoch stats (loss, balanced train accuracy). Raises TrainingStopped
    before a step when should_stop() is true."""
    opt = torch.optim.SGD(net.parameters(), lr=cfg.lr, momentum=cfg.momentum, weight_decay=cfg.weight_decay)
    if opt_state is not None:
        opt.load_state_dict(opt_state)
    dev = model_device(net)
    frames_t = torch.from_numpy(np.concatenate(walks))
    lens = [len(w) for w in walks]
    groups, steps = group_steps(cfg, lens)
    gen = torch.Generator().manual_seed(int(rng.integers(0, 2**31 - 1)))
    history = []
    for epoch in range(start_epoch, cfg.epochs):
        net.train()
        tot, hits, n = 0.0, np.zeros(2), np.zeros(2)
        for step in range(steps):
            _check_stop(should_stop, epoch)
            _set_lr(opt, rnet_lr(cfg, epoch * steps + step, cfg.epochs * steps))
            walk, t, idx = group_batch(lens, groups, cfg.group_size, cfg.k, rng, cfg.walks_per_batch)
            lab_all = pair_labels(walk, t, cfg.k, cfg.gamma)
            i, j = np.nonzero(lab_all >= 0)  # f only on the labelled pairs
            lab = torch.from_numpy(lab_all[i, j]).to(dev)
            g = net.embed(augment_frames(frames_t[torch.from_numpy(idx)], cfg.augment_shift, gen).to(dev))
            ii, jj = torch.from_numpy(i).to(dev), torch.from_numpy(j).to(dev)
            logits = net.logits_from_keys(net.query_key(g)[ii], net.memory_key(g)[jj])
            loss = balanced_pair_loss(logits, lab)
            opt.zero_grad(set_to_none=True)
            loss.backward()
            opt.step()
            with torch.no_grad():
                pred = logits > 0
                for c in (0, 1):
                    m = lab == c
                    hits[c] += int((pred[m] == bool(c)).sum())
                    n[c] += int(m.sum())
            tot += float(loss.detach())
            if progress is not None:
                progress.update(len(idx))
                progress.set_postfix(epoch=epoch + 1, loss=f"{tot / (step + 1):.3f}",
                                     acc=f"{np.mean(hits / np.maximum(n, 1)):.3f}")
        stats = {"epoch": epoch + 1, "loss": tot / steps, "train_accuracy": float(np.mean(hits / np.maximum(n, 1))),
                 "pairs": int(n.sum()), "lr": opt.param_groups[0]["lr"]}
        history.append(stats)
        if on_epoch is not None:
            on_epoch(epoch + 1, net, opt, stats)
    return history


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
               on_epoch=None, should_stop=None) -> list[dict]:
    """SGD as the paper (lr, momentum, weight decay from cfg) for cfg.epochs epochs over `pairs` indexing `frames`.
    on_epoch(epoch, net, opt, stats) is called after each epoch (checkpoints). Returns per-epoch stats. Raises
    TrainingStopped before a step when should_stop() is true."""
    opt = torch.optim.SGD(net.parameters(), lr=cfg.lr, momentum=cfg.momentum, weight_decay=cfg.weight_decay)
    if opt_state is not None:
        opt.load_state_dict(opt_state)
    frames_t = torch.from_numpy(frames)
    dev = model_device(net)
    steps = -(-len(pairs) // cfg.batch)
    history = []
    for epoch in range(start_epoch, cfg.epochs):
        net.train()
        order = rng.permutation(len(pairs))
        tot, correct, n = 0.0, 0, 0
        for b in range(0, len(order), cfg.batch):
            idx = pairs[order[b:b + cfg.batch]]
            if len(idx) < 2:
                continue
            _check_stop(should_stop, epoch)
            _set_lr(opt, rnet_lr(cfg, epoch * steps + b // cfg.batch, cfg.epochs * steps))
            xi, xj = frames_t[idx[:, 0]].to(dev), frames_t[idx[:, 1]].to(dev)
            y = torch.from_numpy(idx[:, 2]).to(dev)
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
        stats = {"epoch": epoch + 1, "loss": tot / max(n, 1), "train_accuracy": correct / max(n, 1),
                 "lr": opt.param_groups[0]["lr"]}
        history.append(stats)
        if on_epoch is not None:
            on_epoch(epoch + 1, net, opt, stats)
    return history


def fit_rnet(net: ReachabilityNet, walks: list[np.ndarray], cfg, rng: np.random.Generator, progress=None,
             start_epoch: int = 0, opt_state: dict | None = None, on_epoch=None,
             pair_rng: np.random.Generator | None = None, should_stop=None) -> list[dict]:
    """Stage 1 on the frames of `walks` with cfg.sampler ("pairs": the paper's balanced pairs, drawn with pair_rng
    (default rng) so that a resumed run keeps its pairs; "groups": in-batch pairs). Sets progress.total (a tqdm) to
    the work left, in pairs or in frames. Returns per-epoch stats. should_stop (a callable) is asked before every
    SGD step; when it says True, TrainingStopped is raised."""
    left = max(0, cfg.epochs - start_epoch)
    if cfg.sampler == "groups":
        if progress is not None:
            groups, steps = group_steps(cfg, [len(w) for w in walks])
            progress.reset(total=left * steps * groups * cfg.group_size)
            progress.unit = "frame"
        return train_rnet_groups(net, walks, cfg, rng, progress, start_epoch, opt_state, on_epoch, should_stop)
    frames, pairs = stack_walk_pairs(walks, cfg.pairs_per_walk, cfg.k, cfg.gamma, pair_rng or rng)
    if progress is not None:
        progress.reset(total=left * len(pairs))
        progress.unit = "pair"
    return train_rnet(net, frames, pairs, cfg, rng, progress, start_epoch, opt_state, on_epoch, should_stop)


@torch.no_grad()
def predict_pairs(net: ReachabilityNet, frames: np.ndarray, pairs: np.ndarray, batch: int = 256) -> np.ndarray:
    """R's probability for each (i, j) pair; g is computed once per distinct frame."""
    net.eval()
    used = np.unique(pairs[:, :2])
    dev = model_device(net)
    feats = torch.zeros(len(frames), net.feat_dim, device=dev)
    ft = torch.from_numpy(frames)
    for b in range(0, len(used), batch):
        sel = torch.from_numpy(used[b:b + batch])
        feats[sel.to(dev)] = net.embed(ft[sel].to(dev))
    gi, gj = feats[torch.from_numpy(pairs[:, 0]).to(dev)], feats[torch.from_numpy(pairs[:, 1]).to(dev)]
    return torch.sigmoid(net.f(gi, gj)).cpu().numpy()


def pair_metrics(probs: np.ndarray, labels: np.ndarray) -> dict:
    return {"pair_accuracy": float(((probs > 0.5) == labels.astype(bool)).mean()), "roc_auc": roc_auc(probs, labels),
            "n_pairs": int(len(labels))}
