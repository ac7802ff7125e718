"""Issue 12, defect 3, on the training distribution: ours' navigation episodes as the actors run them (an
exploration phase fills the SMB, then goals are SMB entries), with the trained policies of RUN. At every
navigation step it records R(x_t, .) against the goal entry's view and against the exploration frames recorded
just before and after it (its temporal neighbours, offsets -2..2: self-supervised, the agent saw them), and the
true geodesic distance to where the goal view was taken. A goal is kept until 4 steps after the agent truly comes
within 1 m, or the phase ends, so that every rule can be scored on one set of trajectories.

    python docs/results/reach_rules/reach_context.py RUN OUT.json [--episodes N] [--segments SEGS.npz]
"""
import argparse
import copy
import json
import os
import sys

import numpy as np
import torch

from selfnav.evaluation.agents import PolicyAgent, run_house
from selfnav.evaluation.run_eval import agent_cfg, eval_env

OFFSETS = (-2, -1, 0, 1, 2)


def rule_fires(P, rule):
    """P: [T, len(OFFSETS)] probabilities. Returns a boolean [T]."""
    c = OFFSETS.index(0)
    kind, thr, k = rule
    if kind == "peak":  # armed once R > thr; fires the first step R falls k below its highest value since then
        return peak_fires(P[:, c], thr, k)
    if kind == "center":
        above = P[:, c] > thr
    elif kind == "mean":
        above = P.mean(1) > thr
    elif kind == "count":  # at least k of the 5 above thr
        return (P > thr).sum(1) >= k
    elif kind == "min3":  # the centre and its two nearest neighbours all above thr
        above = P[:, c - 1:c + 2].min(1) > thr
    else:
        raise ValueError(kind)
    if k > 1:  # k consecutive steps
        run = np.convolve(above.astype(int), np.ones(k, int))[:len(above)]
        return run >= k
    return above


def peak_fires(p, thr, drop):
    """p: [T] R against the goal. True at the first step (and only there) where p has fallen more than `drop` below
    its highest value since it first rose above thr: the agent has passed R's peak (session 49)."""
    out = np.zeros(len(p), bool)
    top = None
    for t, v in enumerate(p):
        if top is None:
            top = v if v > thr else None
        elif v < top - drop:
            out[t] = True
            break
        else:
            top = max(top, v)
    return out


RULES = [("center", 0.5, 1), ("center", 0.7, 1), ("center", 0.8, 1), ("center", 0.9, 1), ("center", 0.95, 1),
         ("center", 0.5, 2),
         ("mean", 0.5, 1), ("mean", 0.7, 1), ("mean", 0.5, 2), ("min3", 0.5, 1), ("min3", 0.7, 1),
         ("count", 0.5, 4), ("count", 0.5, 5), ("count", 0.7, 4),
         ("peak", 0.5, 0.1), ("peak", 0.5, 0.2), ("peak", 0.5, 0.3), ("peak", 0.7, 0.1), ("peak", 0.7, 0.2)]


def score(segs, rule):
    first_d, near_steps, near_fire, far_steps, far_fire, near_segs, near_fired = [], 0, 0, 0, 0, 0, 0
    for P, d in segs:
        f = rule_fires(P, rule)
        near, far = d <= 1.0, d > 3.0
        near_steps += near.sum(); near_fire += (f & near).sum()
        far_steps += far.sum(); far_fire += (f & far).sum()
        if f.any():
            first_d.append(float(d[np.argmax(f)]))
        if near.any():
            near_segs += 1
            near_fired += int((f & near).any())
    fd = np.array(first_d)
    name = {"center": "R(x, x*)", "mean": "mean of 5", "min3": "min of 3", "count": f"{rule[2]} of 5",
            "peak": "R(x, x*)"}[rule[0]]
    if rule[0] == "peak":
        label = f"{name} > {rule[1]}, then falls {rule[2]} below its peak"
    else:
        label = f"{name} > {rule[1]}" + (f", {rule[2]} steps running" if rule[0] != "count" and rule[2] > 1 else "")
    return {"rule": label,
            "segments": len(segs), "fired_segments": int(len(fd)),
            "first_fire_within_1m": float((fd <= 1.0).mean()) if len(fd) else None,
            "first_fire_within_2m": float((fd <= 2.0).mean()) if len(fd) else None,
            "first_fire_median_m": float(np.median(fd)) if len(fd) else None,
            "fires_per_far_step": float(far_fire / max(far_steps, 1)),
            "fires_per_near_step": float(near_fire / max(near_steps, 1)),
            "near_segments_fired": float(near_fired / max(near_segs, 1)), "near_segments": near_segs}


@torch.no_grad()
def collect(run, episodes, seed=777):
    agent = PolicyAgent.from_run(run, seed=seed)
    cfg = agent_cfg(run)
    env = eval_env(run_house(run), cfg)
    base, geo, rnet = env.unwrapped, env.unwrapped.geometry, agent.models["rnet"]
    rng = np.random.default_rng(seed)
    st = cfg.stages
    segs = []
    for ep in range(episodes):
        obs, _ = env.reset(seed=seed + ep)
        agent.reset()
        frames, states = [], []
        t = 0
        for _ in range(st.nav_explore_steps):
            frames.append(obs); states.append(copy.copy(base.state))
            obs, *_ = env.step(agent.act(obs, t))
            t += 1
        mem = agent.memory
        left = st.nav_steps
        while left > 0:
            g = agent.step.embed([obs])
            j = int(rng.choice(mem.goal_candidates(g[0], cfg.memory.tau)))  # as the actors draw goals
            tj = int(mem.steps[j])
            # (an entry added while navigating may lack later neighbours: offsets are clipped to the frames so far)
            idx = [min(max(tj + o, 0), len(frames) - 1) for o in OFFSETS]
            views = [frames[i] if o != 0 else mem.obs[j] for o, i in zip(OFFSETS, idx)]
            keys = rnet.memory_key(agent.step.embed(views))
            field = geo.distance_field(geo.state_node(states[tj]))
            P, D, after = [], [], None
            while left > 0 and (after is None or after < 4):
                frames.append(obs); states.append(copy.copy(base.state))
                obs, *_ = env.step(agent.act(obs, t, mem.obs[j]))
                t += 1
                left -= 1
                q = rnet.query_key(agent.step.embed([obs]))
                P.append(torch.sigmoid(rnet.logits_from_keys(q.expand(len(OFFSETS), -1), keys)).cpu().numpy())
                n = geo.state_node(base.state)
                D.append(float(field[n]) if n is not None else np.inf)
                if after is not None:
                    after += 1
                elif D[-1] <= 1.0:
                    after = 0
            segs.append((np.array(P), np.array(D)))
        print(f"episode {ep + 1}/{episodes}: {len(segs)} goals so far", flush=True)
    env.close()
    return segs


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("run")
    ap.add_argument("out")
    ap.add_argument("--episodes", type=int, default=30)
    ap.add_argument("--segments", help="an .npz of the recorded goals: written after collecting, or read instead of "
                                       "collecting when it exists (to score other rules on the same trajectories)")
    a = ap.parse_args(argv)
    torch.set_num_threads(1)
    if a.segments and os.path.exists(a.segments):
        z = np.load(a.segments)
        cut = np.cumsum(z["lengths"])[:-1]
        segs = list(zip(np.split(z["P"], cut), np.split(z["D"], cut)))
    else:
        segs = collect(a.run, a.episodes)
        if a.segments:
            np.savez_compressed(a.segments, P=np.concatenate([P for P, _ in segs]),
                                D=np.concatenate([d for _, d in segs]), lengths=[len(d) for _, d in segs])
    out = {"run": a.run, "episodes": a.episodes, "offsets": OFFSETS, "rules": [score(segs, r) for r in RULES]}
    with open(a.out, "w") as f:
        json.dump(out, f, indent=1)
    print(f"{len(segs)} goals, {sum(len(d) for _, d in segs)} navigation steps")
    print(f"{'rule':<48} {'fired':>5} {'1st<=1m':>7} {'1st<=2m':>7} {'1st med':>7} {'far/st':>6} {'near/st':>7} "
          f"{'near seg':>8}")
    for r in out["rules"]:
        print(f"{r['rule']:<48} {r['fired_segments']:>5} {r['first_fire_within_1m'] or 0:>7.2f} "
              f"{r['first_fire_within_2m'] or 0:>7.2f} "
              f"{r['first_fire_median_m'] or 0:>7.2f} {r['fires_per_far_step']:>6.3f} {r['fires_per_near_step']:>7.3f} "
              f"{r['near_segments_fired']:>8.2f}")


if __name__ == "__main__":
    sys.exit(main())
