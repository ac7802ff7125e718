"""Ours' navigation policy on goals drawn as its training draws them: entries of its own SMB.

Issue 12's open question: Ours' true arrivals (<= 1 m) per training episode double over the 50 navigation updates,
while its SPL on the eval set's goals does not move. Either the policy learns only the goals training gives it (SMB
entries, views the agent itself saw while exploring, so near where it went) and the eval set's goals (uniform over
the house, random headings) are another distribution; or the training arrivals come from something the protocol does
not score.

This scores, on the same episodes, the policy before navigation training (checkpoints/curve_00000.pt) and after it
(checkpoints/final.pt), and Random actions in the navigation phase, under the evaluation protocol's rules (300
exploration steps from the entrance with the run's explorer, then 300 navigation steps; a goal counts as reached
at a true geodesic distance <= 1 m and the next is given at once; SPL from where each goal was given), with one
change: each goal is an SMB entry the agent does not already stand at (R(x_t, m) < tau, drawn at random, as
actors/core.py `_set_goal` draws them), scored by where that entry was seen. Every arm meets the same exploration
episodes and seeded goal draws, so the first goal of each episode is the same goal from the same place in every arm;
later goals are drawn by the same rule from wherever each arm's agent is.

    python docs/results/smb_goals/smb_goals.py RUN [RUN ...] --goals 40 --out FILE.json
    python docs/results/smb_goals/smb_goals.py --table FILE.json [FILE.json ...]   # the tables: pooled, first goals

RUN: a trained Ours run (with checkpoints/curve_00000.pt and final.pt). Reads checkpoints only; trains nothing.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time

import numpy as np
import torch

from selfnav.evaluation.agents import PolicyAgent, run_house
from selfnav.evaluation.episodes import SUCCESS_RADIUS, pursue_goal
from selfnav.evaluation.metrics import breakdown, goal_columns, spl, standard_error, spl_terms, success_rate
from selfnav.evaluation.run_eval import agent_cfg, eval_env
from selfnav.storage.atomic import atomic_write_text


class _Recorder:
    """The agent under evaluation, noting where each view that enters its SMB was seen (ground truth, aligned
    with the memory's entries); random_nav: uniformly random actions while navigating (the SMB still grows)."""

    def __init__(self, agent: PolicyAgent, base, random_nav: bool, seed: int):
        self.agent, self.base, self.random_nav = agent, base, random_nav
        self.rng = np.random.default_rng(seed)
        self.seen = []

    def act(self, obs, t, view=None) -> int:
        before, state = self.agent.memory.size, self.base.state
        if self.random_nav and view is not None:
            self.agent.step.observe([obs], [t])
            a = int(self.rng.integers(0, 3))
        else:
            a = self.agent.act(obs, t, view)
        if self.agent.memory.size > before:
            self.seen.append(state)
        return a


def smb_goal_eval(env, agent: PolicyAgent, n_goals: int, explore_steps: int, nav_steps: int, tau: float,
                  seed: int = 0, random_nav: bool = False) -> list[dict]:
    """The protocol above; random_nav: uniformly random actions while navigating (the SMB still grows)."""
    records, episode = [], 0
    while len(records) < n_goals:
        obs, _ = env.reset(seed=seed + episode)
        agent.reset()
        agent.gen.manual_seed(seed + episode)  # the exploration phase is the same episode in every arm
        goal_rng = np.random.default_rng(seed + episode)
        rec = _Recorder(agent, env.unwrapped, random_nav, 10_000 + seed + episode)
        t = 0
        for _ in range(explore_steps):
            obs, *_ = env.step(rec.act(obs, t))
            t += 1
        steps_left = nav_steps
        while steps_left > 0 and len(records) < n_goals:
            j = int(goal_rng.choice(agent.memory.goal_candidates(agent.step.embed([obs])[0], tau)))
            obs, t, trial = pursue_goal(env, rec, obs, t, rec.seen[j], agent.memory.obs[j].copy(), steps_left)
            steps_left -= trial["steps"]
            # smb_size: the memory's size when the goal ended (it grows while navigating)
            records.append({"episode": episode, "entry": j, "smb_size": int(agent.memory.size), **trial})
        episode += 1
    return records


def summary(records: list[dict]) -> dict:
    s, l, d = goal_columns(records)
    return {"n_goals": len(records), "spl": spl(s, l, d), "spl_se": standard_error(spl_terms(s, l, d)),
            "success": success_rate(s), "mean_shortest_m": float(np.mean(l)),
            "reached_at_once": float(np.mean(np.asarray(l) <= SUCCESS_RADIUS)),
            "breakdown": breakdown(s, l, d), "episodes": len({r["episode"] for r in records})}


def _pm(values) -> str:
    """'mean ± SE' of per-goal values, in percent (no SE for a single value)."""
    se = standard_error(values)
    return f"{100 * np.mean(values):.1f}" + ("" if se is None else f" ± {100 * se:.1f}")


def pooled(out: dict) -> str:
    """Per arm, over every run in `out`: SPL and success over all goals pooled (standard error over the runs'
    SPLs when there are several), mean shortest path, and the share of goals met within 1 m at once."""
    lines = ["| arm | runs | goals | SPL % (SE over runs) | success % | mean shortest m | met at once % |",
             "|---|---|---|---|---|---|---|"]
    for arm in ("untrained", "trained", "random_nav"):
        rows = [v for k, v in out.items() if k.rsplit(":", 1)[1] == arm]
        if not rows:
            continue
        goals = [g for v in rows for g in v["goals"]]
        s = summary(goals)
        se = standard_error([v["spl"] for v in rows])
        lines.append(f"| {arm} | {len(rows)} | {len(goals)} | {100 * s['spl']:.1f}"
                     f"{'' if se is None else f' ± {100 * se:.1f}'} | {100 * s['success']:.0f} | "
                     f"{s['mean_shortest_m']:.1f} | {100 * s['reached_at_once']:.0f} |")
    return "\n".join(lines)


def first_goals(out: dict) -> str:
    """The first goal of every episode that all three arms of a run scored: the same start and the same goal in
    every arm (the exploration is shared and the draw is seeded), so the arms compare goal by goal."""
    arms = ("untrained", "trained", "random_nav")
    agg = {a: [] for a in arms}
    for run in sorted({k.rsplit(":", 1)[0] for k in out}):
        if not all(f"{run}:{a}" in out for a in arms):
            continue
        firsts = {}
        for a in arms:
            firsts[a] = {}
            for g in out[f"{run}:{a}"]["goals"]:
                firsts[a].setdefault(g["episode"], g)
        for e in sorted(set.intersection(*(set(f) for f in firsts.values()))):
            if len({round(firsts[a][e]["shortest_m"], 6) for a in arms}) != 1:
                raise ValueError(f"{run}, episode {e}: the arms' first goals differ; were they run by other code?")
            for a in arms:
                agg[a].append(firsts[a][e])

    def terms(a):
        gs = agg[a]
        return (spl_terms(*goal_columns(gs)),
                np.array([g["success"] for g in gs], float), np.array([g["steps"] for g in gs]))

    lines = ["| arm | first goals | SPL % | success % | median steps of a success |", "|---|---|---|---|---|"]
    for a in arms:
        t, s, st = terms(a)
        lines.append(f"| {a} | {len(t)} | {_pm(t)} | {_pm(s)} | {np.median(st[s > 0]) if s.any() else float('nan'):.0f} |")
    lines += ["", "| paired difference | SPL points | success points |", "|---|---|---|"]
    for a, b in (("trained", "untrained"), ("trained", "random_nav"), ("untrained", "random_nav")):
        (ta, sa, _), (tb, sb, _) = terms(a), terms(b)
        lines.append(f"| {a} - {b} | {'+' if (ta - tb).mean() >= 0 else ''}{_pm(ta - tb)} | "
                     f"{'+' if (sa - sb).mean() >= 0 else ''}{_pm(sa - sb)} |")
    lines += ["", "| arm | goal's shortest m | first goals | success % | SPL % | median walked / shortest of a success |",
              "|---|---|---|---|---|---|"]
    for a in arms:
        for lo, hi in ((0.0, 2.5), (2.5, 5.0), (5.0, math.inf)):
            gs = [g for g in agg[a] if lo <= g["shortest_m"] < hi]
            won = [g["walked_m"] / g["shortest_m"] for g in gs if g["success"] and g["shortest_m"] > 0]
            t = spl_terms(*goal_columns(gs))
            lines.append(f"| {a} | {lo:g}-{hi:g} | {len(gs)} | {100 * np.mean([g['success'] for g in gs]):.0f} | "
                         f"{100 * t.mean():.0f} | {np.median(won) if won else float('nan'):.2f} |")
    return "\n".join(lines)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("runs", nargs="*", help="trained Ours runs (RUN/checkpoints/curve_00000.pt and final.pt)")
    p.add_argument("--goals", type=int, default=40, help="goals per arm and run (default 40)")
    p.add_argument("--seed", type=int, default=0,
                   help="episode e resets the env with seed + e: a second sample needs a seed far from the first's")
    p.add_argument("--out", help="JSON file for the per-run, per-arm summaries (resumed when it exists)")
    p.add_argument("--table", nargs="+", metavar="FILE", help="print the tables of these --out files only")
    a = p.parse_args(argv)
    if a.table:
        out = {k: v for path in a.table for k, v in json.load(open(path)).items()}
        print(pooled(out) + "\n\n" + first_goals(out))
        return 0
    if not a.runs or not a.out:
        p.error("give RUN... and --out (or --table FILE...)")
    torch.set_num_threads(1)
    out = json.load(open(a.out)) if os.path.exists(a.out) else {}
    for run in a.runs:
        for name in ("curve_00000.pt", "final.pt"):
            if not os.path.exists(os.path.join(run, "checkpoints", name)):
                sys.exit(f"{run}: no checkpoints/{name}; smb_goals.py needs a trained Ours run")
        cfg = agent_cfg(run)
        env = eval_env(run_house(run), cfg)
        st = cfg.stages
        for arm, ck, rnd in (("untrained", "curve_00000.pt", False), ("trained", "final.pt", False),
                             ("random_nav", "final.pt", True)):
            key = f"{run}:{arm}" if a.seed == 0 else f"{run}@seed{a.seed}:{arm}"  # one sample of goals per seed
            if key in out:
                continue
            t0 = time.time()
            agent = PolicyAgent.from_run(run, seed=a.seed, checkpoint=os.path.join(run, "checkpoints", ck))
            rec = smb_goal_eval(env, agent, a.goals, st.nav_explore_steps, st.nav_steps, cfg.memory.tau,
                                seed=a.seed, random_nav=rnd)
            out[key] = {**summary(rec), "seconds": round(time.time() - t0, 1), "goals": rec}
            se = out[key]["spl_se"]  # None for a single goal
            print(f"{key}: SPL {100 * out[key]['spl']:.1f}{'' if se is None else f' ± {100 * se:.1f}'}, success "
                  f"{100 * out[key]['success']:.0f}%, mean shortest {out[key]['mean_shortest_m']:.1f} m, "
                  f"{out[key]['seconds']:.0f} s", flush=True)
            atomic_write_text(a.out, json.dumps(out, indent=1))
        env.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
