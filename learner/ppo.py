"""PPO: GAE and the clipped losses as pure functions of tensors, and the update step over whole episodes.

Batch layout (one stage's PPO batch, E episodes of T steps, episodes padded to the same T):
    obs [E, T, H, W, 3] uint8     actions [E, T] int64      logp, values, rewards [E, T] float
    dones [E, T] bool (the step ends an episode or a navigation goal)      valid [E, T] bool (stale/padded: False)
    t [E, T] int64 (step within the episode, for memory masking)
    last_value [E] float, optional (V after step T-1; the learner folds time-limit bootstraps into the last reward)
    mem [E, J, D] float, mem_step [E, J] int64 (-1 pads)  (memory policies)
    goal_images [E, G, H, W, 3] uint8, goal_id [E, T] int64              (navigation policies)
    feat [E, T, D], goal_feats [E, G, D] float: g(x_t) and g(x*)          (policies that see g or recent views)
    recent_step [E, T] int64: t, -1 on padding         (policy.recent_views: feat holds the views' g)
    goal_dist [E, T] float: each step's distance to its goal, -1 where unknown    (ppo.distance_coef)
"""

from __future__ import annotations

import collections
import math
from typing import NamedTuple

import torch
import torch.nn as nn


def gae(rewards: torch.Tensor, values: torch.Tensor, dones: torch.Tensor, last_value: torch.Tensor, gamma: float,
        lam: float) -> tuple[torch.Tensor, torch.Tensor]:
    """Generalised advantage estimation over [E, T] (Schulman et al. 2016):
    delta_t = r_t + gamma * V(s_{t+1}) * (1 - d_t) - V(s_t);  A_t = delta_t + gamma * lam * (1 - d_t) * A_{t+1}.
    d_t marks that step t ended its episode (no bootstrap across it). Returns (advantages, returns = A + V)."""
    E, T = rewards.shape
    adv = torch.zeros_like(rewards)
    next_adv = torch.zeros(E, dtype=rewards.dtype, device=rewards.device)
    next_value = last_value.to(rewards.dtype)
    notdone = 1.0 - dones.to(rewards.dtype)
    for t in reversed(range(T)):
        delta = rewards[:, t] + gamma * next_value * notdone[:, t] - values[:, t]
        next_adv = delta + gamma * lam * notdone[:, t] * next_adv
        adv[:, t] = next_adv
        next_value = values[:, t]
    return adv, adv + values


class PPOLoss(NamedTuple):
    total: torch.Tensor
    policy: torch.Tensor
    value: torch.Tensor
    entropy: torch.Tensor
    approx_kl: torch.Tensor
    clipfrac: torch.Tensor


def ppo_loss(new_logp, old_logp, adv, new_value, returns, entropy, valid, clip: float, value_coef: float,
             entropy_coef: float) -> PPOLoss:
    """The clipped surrogate (Schulman et al. 2017) with value loss and entropy bonus, averaged over valid steps:
    L = -min(rho A, clip(rho, 1-eps, 1+eps) A) + c_v (V - R)^2 / 2 - c_e H, rho = exp(logp - logp_old)."""
    w = valid.to(new_logp.dtype)
    n = w.sum().clamp(min=1.0)
    ratio = torch.exp(new_logp - old_logp)
    surr = torch.minimum(ratio * adv, torch.clamp(ratio, 1 - clip, 1 + clip) * adv)
    pol = -(surr * w).sum() / n
    val = 0.5 * (((new_value - returns) ** 2) * w).sum() / n
    ent = (entropy * w).sum() / n
    with torch.no_grad():
        kl = (((ratio - 1) - (new_logp - old_logp)) * w).sum() / n
        cf = (((ratio - 1).abs() > clip).to(w.dtype) * w).sum() / n
    return PPOLoss(pol + value_coef * val - entropy_coef * ent, pol, val, ent, kl, cf)


def make_optimizer(params, cfg) -> tuple[torch.optim.Optimizer, torch.optim.lr_scheduler.LambdaLR]:
    """RMSprop as the paper (lr 1e-4, alpha 0.98, eps 1e-5, weight decay 1e-7) with linear warm-up."""
    opt = torch.optim.RMSprop(params, lr=cfg.lr, alpha=cfg.rms_alpha, eps=cfg.rms_eps, weight_decay=cfg.weight_decay)
    warm = max(1, cfg.warmup_steps)
    sched = torch.optim.lr_scheduler.LambdaLR(opt, lambda s: min(1.0, (s + 1) / warm))
    return opt, sched


def _select(batch: dict, idx: torch.Tensor) -> dict:
    """The episodes idx (a 1-D index) of every batched tensor. index_select, not v[idx]: on the uint8 views
    [E, T, H, W, 3] advanced indexing took 34 ms per minibatch of 2 cpu-preset episodes, index_select 3.8 ms."""
    return {k: v.index_select(0, idx) for k, v in batch.items() if isinstance(v, torch.Tensor) and v.dim() > 0}


def policy_forward(policy: nn.Module, mb: dict, with_distance: bool = False):
    """Logits [E, T, A] and values [E, T] for a minibatch of whole episodes (and with_distance, the distance head's
    prediction [E, T]). A navigation batch's goals go in as the episodes' G goal views with each step's goal_id: the
    policy CNN runs once per goal. With recent_step, the episode's own views (feat) are the recent views each step
    attends to (policy.recent_views)."""
    recent = mb.get("feat") if "recent_step" in mb else None
    return policy(mb["obs"], mb.get("t"), mb.get("mem"), mb.get("mem_step"), mb.get("goal_images"), mb.get("feat"),
                  mb.get("goal_feats"), mb.get("goal_id"), recent, mb.get("recent_step"), with_distance=with_distance)


DISTANCE_CAP = 20.0
"""Distances beyond this (edges or metres) are learnt as this: far is far."""


def distance_target(dist: torch.Tensor) -> torch.Tensor:
    """What the distance head learns for a distance d: log(1 + min(d, DISTANCE_CAP)), so that a step's error counts
    relative to the distance (1 edge off at 2 weighs more than at 15)."""
    return torch.log1p(dist.clamp(max=DISTANCE_CAP))


class DistanceLoss(NamedTuple):
    loss: torch.Tensor
    known: torch.Tensor
    """The share of valid steps with a known distance."""
    explained: float
    """1 - Var(target - pred) / Var(target) over those steps: 0 for a head that predicts the mean, nan with fewer
    than 2 of them or one distance only."""


def distance_loss(pred: torch.Tensor, dist: torch.Tensor, valid: torch.Tensor) -> DistanceLoss:
    """The auxiliary distance loss (ppo.distance_coef): Huber(pred, distance_target(d)) averaged over the valid
    steps with a known d (d >= 0; the wire's -1 or inf: no path)."""
    known = valid & torch.isfinite(dist) & (dist >= 0)
    w = known.to(pred.dtype)
    target = distance_target(torch.where(known, dist, torch.zeros_like(dist)))
    err = nn.functional.smooth_l1_loss(pred, target, reduction="none")
    return DistanceLoss((err * w).sum() / w.sum().clamp(min=1.0), w.sum() / valid.sum().clamp(min=1),
                        _explained_variance(pred.detach(), target, known))


def normalise_advantages(adv: torch.Tensor, valid: torch.Tensor, std: float | None = None) -> torch.Tensor:
    """(A - mean) / (std + 1e-8), the mean over the valid steps only (with none, over every step); std: the given
    one, else the (unbiased) std over the valid steps, taken as 1 with one valid step."""
    m = adv[valid].mean() if valid.any() else adv.mean()
    if std is None:
        std = adv[valid].std() if valid.sum() > 1 else torch.tensor(1.0, device=adv.device)
    return (adv - m) / (std + 1e-8)


class RunningMoments:
    """The count, mean and variance of every value seen so far, merged batch by batch (Chan et al.'s pairwise
    update), for scaling advantages by their spread over the whole stage rather than one batch's."""

    def __init__(self, count: float = 0.0, mean: float = 0.0, m2: float = 0.0):
        self.count, self.mean, self.m2 = float(count), float(mean), float(m2)

    def update(self, x: torch.Tensor) -> None:
        n = x.numel()
        if n == 0:
            return
        x = x.detach().double()
        bm, bm2 = float(x.mean()), float(((x - x.mean()) ** 2).sum())
        total = self.count + n
        delta = bm - self.mean
        self.m2 += bm2 + delta * delta * self.count * n / total
        self.mean += delta * n / total
        self.count = total

    @property
    def std(self) -> float:
        """The unbiased standard deviation; 1 before two values were seen."""
        return math.sqrt(self.m2 / (self.count - 1)) if self.count > 1 else 1.0

    def state(self) -> tuple[float, float, float]:
        return self.count, self.mean, self.m2


def scale_advantages(adv: torch.Tensor, valid: torch.Tensor, mode: str, moments: RunningMoments | None) -> torch.Tensor:
    """batch: normalise_advantages (PPO's usual per-batch z-score). running: centred on the batch's mean over its
    valid steps, divided by the standard deviation of every valid advantage of the stage so far, this batch's
    included (`moments`, updated here), so that a batch without reward, whose advantages are the critic's small
    errors, makes a small step instead of one as large as a rewarded batch's."""
    if mode == "batch":
        return normalise_advantages(adv, valid)
    if mode != "running" or moments is None:
        raise ValueError(f"advantage scaling {mode!r} needs 'batch', or 'running' with its moments")
    moments.update(adv[valid])
    return normalise_advantages(adv, valid, moments.std)


def hindsight_goals(dones: torch.Tensor, valid: torch.Tensor, horizon: int,
                    generator: torch.Generator | None = None) -> tuple[torch.Tensor, torch.Tensor]:
    """Hindsight goals over [E, T]: for step t, u = t + k with k uniform over 1..min(horizon, end_t - t), end_t the
    last step of t's goal segment (the first step >= t that is done: an arrival, a goal switch, a respawn or the
    episode's end), so that the agent went from x_t to x_u along its own path without a jump. Returns (u [E, T]
    int64, mask [E, T] bool): mask is False where t has no later step in its segment, or t or u is not valid (u = t
    there)."""
    E, T = dones.shape
    t_idx = torch.arange(T, device=dones.device)[None].expand(E, T)
    # end_t: the smallest done step >= t (T - 1 if none), a running minimum from the right
    end = torch.where(dones, t_idx, T - 1).flip(1).cummin(1).values.flip(1)
    room = (end - t_idx).clamp(max=horizon)
    draw = torch.rand(E, T, generator=generator).to(dones.device)
    k = 1 + torch.minimum((draw * room).long(), (room - 1).clamp(min=0))
    u = torch.where(room >= 1, t_idx + k, t_idx)
    rows = torch.arange(E, device=dones.device)[:, None]
    mask = valid & (room >= 1) & valid[rows, u]
    return torch.where(mask, u, t_idx), mask


def hindsight_loss(policy: nn.Module, mb: dict) -> tuple[torch.Tensor, torch.Tensor]:
    """Goal-conditioned supervised learning on the agent's own steps: -log pi(a_t | x_t, x* = x_u) averaged over
    mb["hind_mask"], each step's goal being the view x_u (and g(x_u) for a policy that sees g) it reached u - t
    steps later (`hindsight_goals`). Returns (loss, the share of those steps whose most likely action is a_t)."""
    rows = torch.arange(mb["obs"].shape[0], device=mb["obs"].device)[:, None]
    u = mb["hind_u"]
    # each step's own goal view (no goal_id), and its g for a policy that sees g
    relabelled = {**mb, "goal_images": mb["obs"][rows, u], "goal_id": None,
                  "goal_feats": mb["feat"][rows, u] if "feat" in mb else None}
    logits, _ = policy_forward(policy, relabelled)
    logp = torch.log_softmax(logits, -1).gather(-1, mb["actions"][..., None]).squeeze(-1)
    w = mb["hind_mask"].to(logp.dtype)
    n = w.sum().clamp(min=1.0)
    with torch.no_grad():
        acc = ((logits.argmax(-1) == mb["actions"]).to(w.dtype) * w).sum() / n
    return -(logp * w).sum() / n, acc


def reference_kl(logits: torch.Tensor, ref_logits: torch.Tensor, valid: torch.Tensor) -> torch.Tensor:
    """KL(pi || pi_ref) per step, sum_a pi(a) (log pi(a) - log pi_ref(a)), averaged over the valid steps."""
    logp, ref = torch.log_softmax(logits, -1), torch.log_softmax(ref_logits, -1)
    kl = (logp.exp() * (logp - ref)).sum(-1)
    w = valid.to(kl.dtype)
    return (kl * w).sum() / w.sum().clamp(min=1.0)


def ppo_update(policy: nn.Module, opt, sched, batch: dict, cfg, generator: torch.Generator | None = None,
               moments: RunningMoments | None = None, reference: nn.Module | None = None) -> dict:
    """cfg.epochs passes over the batch, each split into cfg.minibatches sets of whole episodes; advantages scaled
    as cfg.adv_norm says (`moments`: the stage's running moments, for 'running'). With a reference policy (the
    explorer, for the navigation stage) and cfg.explorer_kl_coef > 0, KL(policy || reference) on the same steps is
    added to the loss at that weight; with cfg.distance_coef > 0 and the batch's goal_dist, the distance loss
    (`distance_loss`) at that one. Returns the losses' means over the optimiser steps, the gradient norm before
    clipping (mean) and the share of steps it was clipped."""
    with torch.no_grad():
        last_value = batch.get("last_value", torch.zeros_like(batch["rewards"][:, 0]))
        adv, ret = gae(batch["rewards"], batch["values"], batch["dones"], last_value, cfg.gamma, cfg.gae_lambda)
        raw_std = float(adv[batch["valid"]].std()) if int(batch["valid"].sum()) > 1 else math.nan
        adv = scale_advantages(adv, batch["valid"], cfg.adv_norm, moments)
    data = {**batch, "adv": adv, "ret": ret}
    hindsight = cfg.hindsight_coef > 0 and "goal_images" in batch  # navigation policies only
    if hindsight:
        data["hind_u"], data["hind_mask"] = hindsight_goals(batch["dones"], batch["valid"], cfg.hindsight_horizon,
                                                            generator)
    distance = cfg.distance_coef > 0 and "goal_dist" in batch  # navigation batches of a policy with the head
    anchored = reference is not None and cfg.explorer_kl_coef > 0
    if anchored:
        with torch.no_grad():
            data["ref_logits"] = policy_forward(reference.eval(), batch)[0]
    E = batch["actions"].shape[0]
    stats: dict[str, list[float]] = collections.defaultdict(list)  # PPOLoss's fields, then the terms that are on
    norms: list[float] = []
    # Scored as the actors act, with dropout off: with it on in the update only, the ratio is not 1 before any step
    # and clipping drops gradients for no reason. (The policies hold no batch norm, so eval() changes dropout only.)
    policy.eval()
    for _ in range(cfg.epochs):
        perm = torch.randperm(E, generator=generator)
        for chunk in torch.chunk(perm, min(cfg.minibatches, E)):
            mb = _select(data, chunk.to(batch["actions"].device))
            logits, value, *pred = policy_forward(policy, mb, with_distance=distance)
            dist = torch.distributions.Categorical(logits=logits)
            loss = ppo_loss(dist.log_prob(mb["actions"]), mb["logp"], mb["adv"], value, mb["ret"], dist.entropy(),
                            mb["valid"], cfg.clip, cfg.value_coef, cfg.entropy_coef)
            for k, val in zip(PPOLoss._fields, loss):
                stats[k].append(float(val.detach()))
            total = loss.total
            if hindsight:
                h_loss, h_acc = hindsight_loss(policy, mb)
                total = total + cfg.hindsight_coef * h_loss
                stats["hindsight"].append(float(h_loss.detach()))
                stats["hindsight_acc"].append(float(h_acc))
            if distance:
                d = distance_loss(pred[0], mb["goal_dist"], mb["valid"])
                total = total + cfg.distance_coef * d.loss
                stats["distance"].append(float(d.loss.detach()))
                stats["distance_known"].append(float(d.known))
                stats["distance_explained"].append(d.explained)
            if anchored:
                kl_ref = reference_kl(logits, mb["ref_logits"], mb["valid"])
                total = total + cfg.explorer_kl_coef * kl_ref
                stats["explorer_kl"].append(float(kl_ref.detach()))
            opt.zero_grad(set_to_none=True)
            total.backward()
            norms.append(float(nn.utils.clip_grad_norm_(policy.parameters(), cfg.max_grad_norm)))
            opt.step()
            sched.step()
    out = {f"losses/{k}": sum(v) / len(v) for k, v in stats.items()}  # total: PPO's own, without the extra terms
    if "distance_explained" in stats:  # over the minibatches that had two distances or more
        told = [x for x in stats["distance_explained"] if not math.isnan(x)]
        out["losses/distance_explained"] = sum(told) / len(told) if told else math.nan
    out["losses/grad_norm"] = sum(norms) / len(norms)  # before clipping: above max_grad_norm, the clip acted
    out["losses/grad_clipped"] = sum(n > cfg.max_grad_norm for n in norms) / len(norms)
    out["losses/explained_variance"] = _explained_variance(batch["values"], ret, batch["valid"])
    out["charts/lr"] = sched.get_last_lr()[0]
    out["losses/adv_std_raw"] = raw_std  # before scaling: how much signal this batch held
    return out


def _explained_variance(values, returns, valid) -> float:
    """1 - Var(returns - values) / Var(returns) over the valid steps (unbiased variances); nan with fewer than 2
    valid steps or constant returns."""
    y, p = returns[valid], values[valid]
    if len(y) < 2:
        return math.nan
    var = y.var()
    return float(1 - (y - p).var() / var) if var > 0 else math.nan
