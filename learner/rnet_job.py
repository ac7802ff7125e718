"""`selfnav rnet train` / `selfnav rnet eval`: stage 1 on one house, in one process, into a run folder.

A folder holds config.json, rnet.pt (weights), rnet_ckpt.pt (weights + optimiser + epoch, for --resume),
history.json (per-epoch loss and accuracy) and, after eval, rnet_eval.json. `selfnav rnet eval` also takes a
training run folder (the R in its checkpoints).
"""

from __future__ import annotations

import json
import os

import numpy as np
import torch

from selfnav.agent.config import Config
from selfnav.agent.nets import ReachabilityNet
from selfnav.learner.rnet import fit_rnet, pair_metrics, predict_pairs, stack_walk_pairs
from selfnav.sim.env import make_env
from selfnav.sim.rollout import random_walk
from selfnav.storage.atomic import atomic_save, atomic_write_text
from selfnav.storage.progress import progress_bar


def collect_walks(house, cfg: Config, n_walks: int, walk_len: int, seed: int, quiet: bool = False):
    env = make_env(house, cfg, max_steps=walk_len + 1)
    rng = np.random.default_rng(seed)
    with progress_bar(total=n_walks * walk_len, desc="random walks", unit="step", disable=quiet) as bar:
        walks = [random_walk(env, walk_len, rng, progress=bar) for _ in range(n_walks)]
    return env, walks


def walks_to_pairs(walks, cfg: Config, per_walk: int, rng) -> tuple[np.ndarray, np.ndarray]:
    """All frames stacked, and pairs indexing them (each walk's pairs offset into the stack)."""
    return stack_walk_pairs([w.obs for w in walks], per_walk, cfg.rnet.k, cfg.rnet.gamma, rng)


def train_job(house, cfg: Config, out: str, seed: int = 0, resume: bool = False, quiet: bool = False,
              walks: list[np.ndarray] | None = None) -> dict:
    """Stage 1 alone: random walks in `house` (or the given walks' frames [T, H, W, 3], e.g. from recordings), then
    R trained on them, checkpointed every epoch into `out`."""
    os.makedirs(out, exist_ok=True)
    atomic_write_text(os.path.join(out, "config.json"), cfg.to_json())
    with open(os.path.join(out, "house.json"), "w") as f:
        json.dump({"house": house}, f)
    torch.manual_seed(seed)
    r = cfg.rnet
    if walks is None:
        walks = [w.obs for w in collect_walks(house, cfg, r.n_walks, r.walk_len, seed, quiet)[1]]
    else:
        shape = (cfg.env.height, cfg.env.width, 3)
        bad = [w.shape for w in walks if w.shape[1:] != shape]
        if bad:
            raise ValueError(f"the recorded walks have views of shape {bad[0][1:]}, the config {shape}")
    rng = np.random.default_rng(seed + 2)  # the order of the batches; pairs are drawn from seed + 1
    net = ReachabilityNet(r.g_width, r.f_hidden)
    start, opt_state, history = 0, None, []
    ckpt_path = os.path.join(out, "rnet_ckpt.pt")
    if resume and os.path.exists(ckpt_path):
        ck = torch.load(ckpt_path, weights_only=True, map_location="cpu")
        net.load_state_dict(ck["model"])
        start, opt_state, history = ck["epoch"], ck["optim"], ck["history"]
        rng = np.random.default_rng([seed + 2, start])

    def on_epoch(epoch, net, opt, stats):
        history.append(stats)
        atomic_save({"model": net.state_dict(), "optim": opt.state_dict(), "epoch": epoch, "history": history},
                    ckpt_path)
        atomic_save(net.state_dict(), os.path.join(out, "rnet.pt"))
        atomic_write_text(os.path.join(out, "history.json"), json.dumps(history, indent=1))

    with progress_bar(desc="train R", disable=quiet) as bar:
        fit_rnet(net, walks, r, rng, progress=bar, start_epoch=start, opt_state=opt_state,
                 on_epoch=on_epoch, pair_rng=np.random.default_rng(seed + 1))
    if not os.path.exists(os.path.join(out, "rnet.pt")):
        atomic_save(net.state_dict(), os.path.join(out, "rnet.pt"))
    return {"out": out, "frames": int(sum(len(w) for w in walks)), "sampler": r.sampler, "history": history}


def load_rnet(folder: str) -> tuple[ReachabilityNet, Config]:
    """R from an R run folder (`selfnav rnet train`: rnet.pt) or from a training run folder (`selfnav train`: the
    R held by checkpoints/final.pt, stage_navigate.pt or stage_explore.pt, whichever exists first)."""
    path = os.path.join(folder, "config.json")
    if not os.path.exists(path):
        raise FileNotFoundError(f"{folder} is not a run folder: no config.json")
    with open(path) as f:
        cfg = Config.from_dict(json.load(f))
    net = ReachabilityNet(cfg.rnet.g_width, cfg.rnet.f_hidden)
    weights = os.path.join(folder, "rnet.pt")
    if os.path.exists(weights):
        net.load_state_dict(torch.load(weights, weights_only=True, map_location="cpu"))
    else:
        for tag in ("final", "stage_navigate", "stage_explore"):
            ck_path = os.path.join(folder, "checkpoints", f"{tag}.pt")
            if os.path.exists(ck_path):
                ck = torch.load(ck_path, weights_only=True, map_location="cpu")
                if ck["versions"].get("rnet", -1) >= 0:
                    net.load_state_dict(ck["models"]["rnet"])
                    break
        else:
            raise FileNotFoundError(f"{folder} holds no trained R: no rnet.pt and no checkpoint past stage 1")
    net.eval()
    return net, cfg


def walk_nodes(geo, walks) -> np.ndarray:
    """The navigable-grid node of every stacked walk frame's position (-1 off the grid)."""
    return np.array([-1 if n is None else n for n in map(geo.state_node, (s for w in walks for s in w.states))])


def geodesic_pairs(env, walks, rng, n: int, near: float = 1.0, far: float = 3.0, anchors: int = 60) -> np.ndarray:
    """Balanced pairs labelled by true geodesic distance between the frames' positions: 1 if <= near, 0 if >= far.
    Indices refer to the stacked frames of `walks`."""
    geo = env.unwrapped.geometry
    nodes = walk_nodes(geo, walks)
    pos, neg = [], []
    for a in rng.choice(np.flatnonzero(nodes >= 0), size=min(anchors, int((nodes >= 0).sum())), replace=False):
        d = geo.distance_field(int(nodes[a]))
        dd = np.where(nodes >= 0, d[np.maximum(nodes, 0)], np.inf)
        near_idx, far_idx = np.flatnonzero(dd <= near), np.flatnonzero((dd >= far) & np.isfinite(dd))
        near_idx = near_idx[near_idx != a]
        k = n // (2 * anchors) + 1
        if len(near_idx) and len(far_idx):
            pos += [(a, int(j), 1) for j in rng.choice(near_idx, k)]
            neg += [(a, int(j), 0) for j in rng.choice(far_idx, k)]
    m = min(len(pos), len(neg))
    return np.array(pos[:m] + neg[:m], np.int64).reshape(-1, 3)


def label_ceiling(env, walks, pairs: np.ndarray) -> dict:
    """How far temporal labels can be predicted from where the frames were taken: the accuracy, on these pairs, of
    the best rule "reachable iff the geodesic distance between the two positions <= d" (an oracle that knows the
    positions, d chosen on the same pairs). Random walks revisit places, so some pairs >= gamma*k steps apart stand
    side by side: no R reaches much above this figure."""
    geo = env.unwrapped.geometry
    nodes = walk_nodes(geo, walks)
    d = np.full(len(pairs), np.inf)
    for a in np.unique(pairs[:, 0]):
        rows = np.flatnonzero(pairs[:, 0] == a)
        if nodes[a] < 0:
            continue
        other = nodes[pairs[rows, 1]]
        field = geo.distance_field(int(nodes[a]))
        d[rows] = np.where(other >= 0, field[np.maximum(other, 0)], np.inf)
    y = pairs[:, 2].astype(bool)
    best = (0.0, 0.0)
    for thr in np.arange(0.0, 6.01, 0.25):
        best = max(best, (float(((d <= thr) == y).mean()), float(thr)))
    return {"pair_accuracy": best[0], "distance_m": best[1]}


REACH_BUCKETS_M = (0.0, 1.0, 2.0, 3.0, 5.0, float("inf"))
REACH_THRESHOLDS = (0.5, 0.7, 0.9, 0.95)


def distance_pairs(env, walks, rng, anchors: int = 60, per_anchor: int = 300) -> tuple[np.ndarray, np.ndarray]:
    """Random frame pairs of `walks` (indices into their stacked frames [P, 2]), `per_anchor` partners for each of
    `anchors` anchors, with the true geodesic distance between where the two were taken [P] (m); pairs with a frame
    off the grid or out of reach are left out."""
    geo = env.unwrapped.geometry
    nodes = walk_nodes(geo, walks)
    on = np.flatnonzero(nodes >= 0)
    rows, dist = [], []
    for a in rng.choice(on, size=min(anchors, len(on)), replace=False):
        field = geo.distance_field(int(nodes[a]))
        js = rng.choice(on, size=min(per_anchor, len(on)), replace=False)
        rows += [(a, int(j)) for j in js]
        dist.append(field[nodes[js]])
    pairs, d = np.array(rows, np.int64), np.concatenate(dist)
    keep = np.isfinite(d)
    return pairs[keep], d[keep]


def reach_by_distance(net, env, walks, frames: np.ndarray, rng, anchors: int = 60, per_anchor: int = 300,
                      thresholds=REACH_THRESHOLDS, buckets=REACH_BUCKETS_M) -> dict:
    """How often R(x, x*) > thr fires when x is d metres (geodesic) from where x* was taken, per distance bucket:
    the navigation stage's "reached" (R > tau) against evaluation's (d <= 1 m). Random frame pairs of fresh walks
    (`distance_pairs`)."""
    pairs, d = distance_pairs(env, walks, rng, anchors, per_anchor)
    p = predict_pairs(net, frames, pairs)
    out = {"buckets": [], "thresholds": list(thresholds)}
    for lo, hi in zip(buckets[:-1], buckets[1:]):
        m = (d >= lo) & (d < hi)
        out["buckets"].append({"from_m": lo, "to_m": hi if np.isfinite(hi) else None, "n": int(m.sum()),
                               "fires": {str(t): float((p[m] > t).mean()) if m.any() else None for t in thresholds}})
    # among the pairs where R fires, the share truly within 1 m (on this mix of distances)
    out["within_1m_when_fired"] = {str(t): float((d[p > t] < 1.0).mean()) if (p > t).any() else None
                                   for t in thresholds}
    return out


def eval_job(folder: str, seed: int = 12345, n_walks: int = 2, walk_len: int | None = None,
             n_pairs: int = 4000, quiet: bool = False) -> dict:
    """pair_accuracy and roc_auc on temporally labelled pairs from fresh random walks, and the same two on pairs
    labelled by geodesic distance (near <= 1 m, far >= 3 m)."""
    net, cfg = load_rnet(folder)
    with open(os.path.join(folder, "house.json")) as f:
        house = json.load(f)["house"]
    walk_len = walk_len or min(cfg.rnet.walk_len, 2000)
    env, walks = collect_walks(house, cfg, n_walks, walk_len, seed, quiet)
    rng = np.random.default_rng(seed)
    frames, pairs = walks_to_pairs(walks, cfg, n_pairs // n_walks, rng)
    out = {"house": house, "preset": cfg.preset, "temporal": pair_metrics(predict_pairs(net, frames, pairs),
                                                                           pairs[:, 2])}
    out["temporal"]["label_ceiling"] = label_ceiling(env, walks, pairs)
    gp = geodesic_pairs(env, walks, rng, n_pairs)
    out["geodesic"] = pair_metrics(predict_pairs(net, frames, gp), gp[:, 2]) if len(gp) else {"n_pairs": 0}
    out["reach_by_distance"] = reach_by_distance(net, env, walks, frames, rng)
    out["pair_accuracy"] = out["temporal"]["pair_accuracy"]
    out["roc_auc"] = out["temporal"]["roc_auc"]
    atomic_write_text(os.path.join(folder, "rnet_eval.json"), json.dumps(out, indent=1))
    env.close()
    return out


def format_eval(res: dict) -> str:
    """`eval_job`'s result as text: pair accuracy and ROC AUC, temporal and geodesic, and the label ceiling."""
    t, g = res["temporal"], res["geodesic"]
    c = t["label_ceiling"]
    lines = [f"temporal pairs: accuracy {t['pair_accuracy']:.3f}  roc_auc {t['roc_auc']:.3f}  (n={t['n_pairs']})",
             f"  label ceiling (oracle on true geodesic distance <= {c['distance_m']} m): {c['pair_accuracy']:.3f}"]
    if g.get("n_pairs"):
        lines.append(f"geodesic pairs: accuracy {g['pair_accuracy']:.3f}  roc_auc {g['roc_auc']:.3f}  "
                     f"(n={g['n_pairs']})")
    rb = res.get("reach_by_distance")
    if rb:
        lines.append("R(x, x*) > thr fires, by geodesic distance of x from x*: " + ", ".join(
            f"thr {t}" for t in rb["thresholds"]))
        for b in rb["buckets"]:
            span = f"{b['from_m']:g}-{'' if b['to_m'] is None else format(b['to_m'], 'g')} m"
            lines.append(f"  {span:>8} (n={b['n']:5d}): " + "  ".join(
                "—" if v is None else f"{v:.2f}" for v in b["fires"].values()))
    return "\n".join(lines)
