"""Issue 12, defect 3: a second reachability head with a smaller action distance, fitted offline on a trained run's
frozen g, and scored beside R where the navigation stage uses R's "reached".

R is trained with positives within k = 5 actions (the paper's), and at the cpu preset's 1 m steps "within 5 actions"
is up to 5 m; the training reward's "reached" (R > tau) fires a median 3 m from the goal, while evaluation's success
is 1 m. This fits h = f'(g(x_i), g(x_j)), f' of R's f's shape, on g's features of fresh random walks in the run's
house with positives within K actions (default 1) and negatives at least GAMMA * K apart: the same self-supervised
labels at a finer scale, g untouched. Then, on held-out walks, how often R and h fire by true distance; and along the
run's own navigation episodes (an exploration phase, then goals drawn from the SMB as training draws them), where
each rule's first firing comes.

    python docs/results/reach_k1/fit_head.py RUN OUT_DIR [--k 1] [--gamma 5] [--walks 10] [--episodes 20]
"""
import argparse
import copy
import json
import os
import sys
import time

import numpy as np
import torch
from torch import nn

from selfnav.agent.nets import InferenceG
from selfnav.evaluation.agents import PolicyAgent, run_house
from selfnav.evaluation.run_eval import agent_cfg, eval_env
from selfnav.learner.rnet import balanced_pair_loss, sample_pairs
from selfnav.learner.rnet_job import collect_walks, distance_pairs, load_rnet

BUCKETS = (0.0, 0.5, 1.0, 1.5, 2.0, 3.0, 5.0, np.inf)
THRESHOLDS = (0.5, 0.7, 0.9)


class Head(nn.Module):
    """f' of R's f's shape: W_a g_i + W_b g_j + b, then ReLU, a hidden layer, ReLU, one logit."""

    def __init__(self, d: int, hidden: int):
        super().__init__()
        self.f_a, self.f_b = nn.Linear(d, hidden), nn.Linear(d, hidden, bias=False)
        self.f_rest = nn.Sequential(nn.ReLU(), nn.Linear(hidden, hidden), nn.ReLU(), nn.Linear(hidden, 1))

    def forward(self, gi, gj):
        return self.f_rest(self.f_a(gi) + self.f_b(gj)).squeeze(-1)


@torch.no_grad()
def embed_all(gnet, frames, batch=256):
    return torch.cat([gnet(torch.from_numpy(frames[i:i + batch])) for i in range(0, len(frames), batch)])


def fit(head, feats, walk_lens, k, gamma, steps, rng, batch=2048, lr=1e-3):
    starts = np.concatenate([[0], np.cumsum(walk_lens)[:-1]])
    opt = torch.optim.Adam(head.parameters(), lr=lr)
    losses = []
    for s in range(steps):
        w = rng.integers(0, len(walk_lens), 1)[0]
        p = sample_pairs(int(walk_lens[w]), batch, k, gamma, rng)
        i, j = p[:, 0] + starts[w], p[:, 1] + starts[w]
        loss = balanced_pair_loss(head(feats[i], feats[j]), torch.from_numpy(p[:, 2]))
        opt.zero_grad()
        loss.backward()
        opt.step()
        losses.append(float(loss))
    return float(np.mean(losses[-50:]))


@torch.no_grad()
def temporal_accuracy(score, feats, walk_lens, k, gamma, rng, n=4000):
    starts = np.concatenate([[0], np.cumsum(walk_lens)[:-1]])
    acc = []
    for w, (s, L) in enumerate(zip(starts, walk_lens)):
        p = sample_pairs(int(L), n // len(walk_lens), k, gamma, rng)
        prob = torch.sigmoid(score(feats[p[:, 0] + s], feats[p[:, 1] + s])).numpy()
        acc.append(((prob > 0.5) == (p[:, 2] == 1)).mean())
    return float(np.mean(acc))


@torch.no_grad()
def by_distance(scores, feats, env, walks, rng, anchors=60, per_anchor=300):
    """For each scorer, the share of pairs it fires on (prob > thr) per true geodesic distance bucket."""
    pairs, d = distance_pairs(env, walks, rng, anchors, per_anchor)
    out = {}
    for name, score in scores.items():
        p = torch.sigmoid(score(feats[pairs[:, 0]], feats[pairs[:, 1]])).numpy()
        out[name] = [{"from_m": lo, "to_m": None if np.isinf(hi) else hi, "n": int(((d >= lo) & (d < hi)).sum()),
                      "fires": {str(t): float((p[(d >= lo) & (d < hi)] > t).mean()) for t in THRESHOLDS}}
                     for lo, hi in zip(BUCKETS[:-1], BUCKETS[1:])]
    return out


@torch.no_grad()
def collect(run, episodes, seed=777):
    """Ours' navigation episodes as training runs them, with the run's policies: per goal, g of every navigation
    view, g of the goal entry's view, and the true geodesic distance to where it was taken. A goal is kept until 4
    steps after the agent truly comes within 1 m, or the phase ends (as reach_rules/reach_context.py)."""
    agent = PolicyAgent.from_run(run, seed=seed)
    cfg = agent_cfg(run)
    env = eval_env(run_house(run), cfg)
    base, geo = env.unwrapped, env.unwrapped.geometry
    rng = np.random.default_rng(seed)
    st = cfg.stages
    segs = []
    for ep in range(episodes):
        obs, _ = env.reset(seed=seed + ep)
        agent.reset()
        states, t = [], 0
        for _ in range(st.nav_explore_steps):
            states.append(copy.copy(base.state))
            obs, *_ = env.step(agent.act(obs, t))
            t += 1
        mem, left = agent.memory, st.nav_steps
        while left > 0:
            g = agent.step.embed([obs])
            j = int(rng.choice(mem.goal_candidates(g[0], cfg.memory.tau)))  # as the actors draw goals
            tj = int(mem.steps[j])
            goal_g = agent.step.embed([mem.obs[j]])[0]
            field = geo.distance_field(geo.state_node(states[tj]))
            G, D, after = [], [], None
            while left > 0 and (after is None or after < 4):
                states.append(copy.copy(base.state))
                obs, *_ = env.step(agent.act(obs, t, mem.obs[j]))
                t += 1
                left -= 1
                G.append(agent.step.embed([obs])[0])
                n = geo.state_node(base.state)
                D.append(float(field[n]) if n is not None else np.inf)
                if after is not None:
                    after += 1
                elif D[-1] <= 1.0:
                    after = 0
            segs.append((torch.stack(G), goal_g, np.array(D)))
        print(f"episode {ep + 1}/{episodes}: {len(segs)} goals so far", flush=True)
    env.close()
    return segs


@torch.no_grad()
def first_firings(segs, score, thr, steps_running):
    first, near_segs, near_fired, far_fire, far_steps = [], 0, 0, 0, 0
    for G, goal, d in segs:
        p = torch.sigmoid(score(G, goal.expand_as(G))).numpy()
        above = p > thr
        if steps_running > 1:
            above = np.convolve(above.astype(int), np.ones(steps_running, int))[:len(above)] >= steps_running
        if above.any():
            first.append(float(d[np.argmax(above)]))
        near = d <= 1.0
        far_steps += int((d > 3.0).sum()); far_fire += int((above & (d > 3.0)).sum())
        if near.any():
            near_segs += 1
            near_fired += int((above & near).any())
    fd = np.array(first)
    return {"threshold": thr, "steps_running": steps_running, "goals": len(segs), "fired": len(fd),
            "first_within_1m": float((fd <= 1.0).mean()) if len(fd) else None,
            "first_within_2m": float((fd <= 2.0).mean()) if len(fd) else None,
            "first_median_m": float(np.median(fd)) if len(fd) else None,
            "fires_per_far_step": far_fire / max(far_steps, 1),
            "true_arrivals_caught": near_fired / max(near_segs, 1), "true_arrivals": near_segs}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("run", help="a training run folder past its exploration stage (R, g and the policies)")
    ap.add_argument("out", help="folder for head.pt and fit_head.json")
    ap.add_argument("--k", type=int, default=1, help="positives within this many actions (R: 5)")
    ap.add_argument("--gamma", type=int, default=5, help="negatives at least gamma * k actions apart")
    ap.add_argument("--walks", type=int, default=10, help="fresh random walks; the last 2 are held out")
    ap.add_argument("--walk-len", type=int, default=4000)
    ap.add_argument("--steps", type=int, default=3000, help="Adam steps of 2048 pairs")
    ap.add_argument("--episodes", type=int, default=20, help="navigation episodes to score the rules on")
    ap.add_argument("--seed", type=int, default=4242)
    a = ap.parse_args(argv)
    torch.set_num_threads(1)
    torch.manual_seed(a.seed)
    os.makedirs(a.out, exist_ok=True)
    rnet, cfg = load_rnet(a.run)
    t0 = time.monotonic()
    env, walks = collect_walks(run_house(a.run), cfg, a.walks, a.walk_len, a.seed, quiet=True)
    gnet = InferenceG(rnet)
    feats = embed_all(gnet, np.concatenate([w.obs for w in walks]))
    lens = np.array([len(w.obs) for w in walks])
    n_fit = int(lens[:-2].sum())
    t1 = time.monotonic()
    head = Head(rnet.feat_dim, cfg.rnet.f_hidden)
    loss = fit(head, feats[:n_fit], lens[:-2], a.k, a.gamma, a.steps, np.random.default_rng(a.seed))
    head.eval()
    torch.save(head.state_dict(), os.path.join(a.out, "head.pt"))
    t2 = time.monotonic()
    held, held_walks = feats[n_fit:], walks[-2:]
    r_score = rnet.f
    rng = np.random.default_rng(a.seed + 1)
    out = {"run": a.run, "k": a.k, "gamma": a.gamma, "walks": a.walks, "walk_len": a.walk_len, "steps": a.steps,
           "final_loss": loss, "seconds": {"walks_and_g": t1 - t0, "fit": t2 - t1},
           "temporal_accuracy_held_out": {
               "head_on_its_labels": temporal_accuracy(head, held, lens[-2:], a.k, a.gamma, rng),
               "R_on_its_labels": temporal_accuracy(r_score, held, lens[-2:], cfg.rnet.k, cfg.rnet.gamma, rng)},
           "fires_by_distance": by_distance({"R": r_score, "head": head}, held, env, held_walks, rng)}
    env.close()
    segs = collect(a.run, a.episodes)
    out["navigation_first_firings"] = {name: [first_firings(segs, s, thr, n) for thr in THRESHOLDS for n in (1, 2)]
                                       for name, s in (("R", r_score), ("head", head))}
    out["seconds"]["navigation"] = time.monotonic() - t2
    with open(os.path.join(a.out, "fit_head.json"), "w") as f:
        json.dump(out, f, indent=1)
    print(json.dumps({k: out[k] for k in ("final_loss", "temporal_accuracy_held_out", "seconds")}, indent=1))
    for name, rows in out["fires_by_distance"].items():
        print(name, " ".join(f"{b['from_m']}-{b['to_m']}: {b['fires']['0.5']:.2f}" for b in rows))
    print(f"{'scorer':<6} {'thr':>4} {'run':>3} {'fired':>5} {'1st<=1m':>7} {'1st<=2m':>7} {'median':>6} "
          f"{'far/st':>6} {'caught':>6}")
    for name, rows in out["navigation_first_firings"].items():
        for r in rows:
            print(f"{name:<6} {r['threshold']:>4} {r['steps_running']:>3} {r['fired']:>5} "
                  f"{r['first_within_1m'] or 0:>7.2f} {r['first_within_2m'] or 0:>7.2f} {r['first_median_m'] or 0:>6.2f} "
                  f"{r['fires_per_far_step']:>6.3f} {r['true_arrivals_caught']:>6.2f}")


if __name__ == "__main__":
    sys.exit(main())
