"""Issue 12, defect 3: how true is R's "reached" along a trained navigation policy's own trajectories, and which
self-supervised rule makes it truer? Runs the evaluation protocol with an observer that records, at every
navigation step, p_t = R(x_t, x*) and the true geodesic distance d_t; then scores arrival rules offline.

    python docs/results/reach_rules/reach_rules.py RUN EVALSET.npz OUT.json [--goals N]
"""
import argparse
import json
import sys

import numpy as np
import torch

from selfnav.evaluation.agents import PolicyAgent, run_house
from selfnav.evaluation.run_eval import agent_cfg, evaluate


class Trace:
    def __init__(self, agent, env, es):
        self.agent, self.es, self.segs, self.cur, self.goal = agent, es, [], None, None

    def episode(self, k, env):
        pass

    @torch.no_grad()
    def step(self, t, obs, env, goal, action=None):
        if goal is None:
            return
        rnet = self.agent.models["rnet"]
        if self.goal != goal:
            self.goal = goal
            self.key = rnet.memory_key(self.agent.step.embed([self.es.views[goal]]))
            self.cur = {"goal": int(goal), "p": [], "d": []}
            self.segs.append(self.cur)
        g = self.agent.step.embed([obs])
        p = float(torch.sigmoid(rnet.logits_from_keys(rnet.query_key(g), self.key))[0])
        geo = env.geometry
        d = float(geo.distance_field(geo.state_node(self.es.states[goal]))[geo.state_node(env.state)])
        self.cur["p"].append(p)
        self.cur["d"].append(d)

    def goal_done(self, record, goal_state):
        self.goal = None


def fires(p, rule):
    """Boolean per step: does the rule say 'reached'?"""
    p = np.asarray(p)
    kind, thr, k = rule
    if kind == "single":
        return p > thr
    if kind == "consec":  # R > thr on k consecutive steps (this one and the k-1 before it)
        above = (p > thr).astype(int)
        run = np.convolve(above, np.ones(k, int))[:len(p)]
        return run >= k
    if kind == "mean":  # mean of the last k p's above thr
        c = np.cumsum(np.r_[0.0, p])
        idx = np.arange(1, len(p) + 1)
        lo = np.maximum(0, idx - k)
        m = (c[idx] - c[lo]) / (idx - lo)
        return (m > thr) & (idx >= k)
    raise ValueError(kind)


RULES = [("single", 0.5, 1), ("single", 0.7, 1), ("single", 0.9, 1), ("consec", 0.5, 2), ("consec", 0.5, 3),
         ("consec", 0.5, 4), ("consec", 0.7, 2), ("consec", 0.7, 3), ("mean", 0.5, 3), ("mean", 0.7, 3)]


def score(segs, rule):
    first_d, steps, near_steps, near_fire, far_steps, far_fire, near_segs, near_segs_fired = [], 0, 0, 0, 0, 0, 0, 0
    for s in segs:
        f, d = fires(s["p"], rule), np.asarray(s["d"])
        steps += len(d)
        near, far = d <= 1.0, d > 3.0
        near_steps += near.sum(); near_fire += (f & near).sum()
        far_steps += far.sum(); far_fire += (f & far).sum()
        if f.any():
            first_d.append(float(d[np.argmax(f)]))
        if near.any():
            near_segs += 1
            near_segs_fired += int((f & near).any())
    first_d = np.array(first_d)
    return {"rule": f"{rule[0]} thr {rule[1]} k {rule[2]}", "segments": len(segs),
            "fired_segments": int(len(first_d)),
            "first_fire_within_1m": float((first_d <= 1.0).mean()) if len(first_d) else None,
            "first_fire_median_m": float(np.median(first_d)) if len(first_d) else None,
            "fires_per_far_step": float(far_fire / max(far_steps, 1)),
            "fires_per_near_step": float(near_fire / max(near_steps, 1)),
            "near_segments_fired": float(near_segs_fired / max(near_segs, 1))}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("run")
    ap.add_argument("evalset")
    ap.add_argument("out")
    ap.add_argument("--goals", type=int, default=None)
    a = ap.parse_args(argv)
    torch.set_num_threads(1)
    agent = PolicyAgent.from_run(a.run)
    holder = {}

    def observer(env, es):
        holder["t"] = Trace(agent, env, es)
        return holder["t"]

    res = evaluate(agent, agent_cfg(a.run), run_house(a.run), a.evalset, a.goals, coverage_episodes=1,
                   observer=observer)
    segs = holder["t"].segs
    out = {"run": a.run, "spl": res["spl"], "success": res["success"], "n_goals": res["n_goals"],
           "rules": [score(segs, r) for r in RULES]}
    with open(a.out, "w") as f:
        json.dump(out, f, indent=1)
    print(f"SPL {res['spl']:.3f}, success {res['success']:.2f}, {len(segs)} goal segments")
    print(f"{'rule':<22} {'fired seg':>9} {'1st<=1m':>8} {'1st med m':>9} {'far/step':>9} {'near/step':>9} {'near seg':>8}")
    for r in out["rules"]:
        print(f"{r['rule']:<22} {r['fired_segments']:>9} {r['first_fire_within_1m'] or 0:>8.2f} "
              f"{r['first_fire_median_m'] or 0:>9.2f} {r['fires_per_far_step']:>9.3f} {r['fires_per_near_step']:>9.3f} "
              f"{r['near_segments_fired']:>8.2f}")


if __name__ == "__main__":
    sys.exit(main())
