"""Evaluation-time search priors (issue 12, session 48): does the search itself move SPL? Each arm evaluates an agent
under `selfnav eval`'s protocol (evaluation.run_eval.evaluate: coverage episodes, then the eval set's goals, each
from wherever the agent stands) with none, one or both of two action priors that need only the RGB view:

- no_reversal (r): a turn is never followed by the opposite turn (no left-right dithering in place);
- no_blocked (b): after a forward step that left the view exactly as it was (blocked by a wall), no forward step.

Neither ever bans every action. The policy's own probabilities are renormalised over the actions left; Random picks
uniformly among them. Agents: random, ours (the run's explorer, then its navigator) and blind (the explorer through
the navigation phase too, never shown the goal). An arm is AGENT or AGENT_PRIORS, e.g. random_rb, ours_b.

    python docs/results/search_prior/search_prior.py RUN EVALSET ARM... [--seeds 0,1] [--workers 2] [--out F.jsonl]

One JSON line per arm and seed (appended to --out): SPL, success, coverage, the per-goal records, and how often each
prior banned an action. Two evaluations at a time, one torch thread each.
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import json
import multiprocessing
import sys
import time

import numpy as np

FORWARD, LEFT, RIGHT = 0, 1, 2


class Prior:
    """Which actions the priors ban at this step, from the last action and whether it changed the view."""

    def __init__(self, flags: str):
        unknown = set(flags) - set("rb")
        if unknown:
            raise ValueError(f"unknown prior flag(s) {sorted(unknown)}: r (no reversal) and b (no blocked forward)")
        self.no_reversal, self.no_blocked = "r" in flags, "b" in flags
        self.counts = {"steps": 0, "reversal_banned": 0, "blocked_banned": 0}
        self.reset()

    def reset(self):
        self.last_a, self.last_obs = None, None

    def banned(self, obs) -> list[int]:
        out = []
        if self.no_reversal and self.last_a in (LEFT, RIGHT):
            out.append(RIGHT if self.last_a == LEFT else LEFT)
            self.counts["reversal_banned"] += 1
        if self.no_blocked and self.last_a == FORWARD and np.array_equal(obs, self.last_obs):
            out.append(FORWARD)
            self.counts["blocked_banned"] += 1
        self.counts["steps"] += 1
        return out

    def record(self, obs, a: int):
        self.last_a, self.last_obs = a, np.array(obs, copy=True)


def with_prior(agent, prior: Prior, policy_agent: bool):
    """Wrap agent.act and agent.reset so that each action is drawn with the prior's bans."""
    act, reset = agent.act, agent.reset
    if policy_agent:
        import torch

        step_policy = agent.step.policy
        state = {"ban": []}

        def policy(*a, **k):  # the policy's logits with the banned actions masked out
            logits, v = step_policy(*a, **k)
            if state["ban"]:
                logits = logits.clone()
                logits[0, state["ban"]] = -torch.inf
            return logits, v

        agent.step.policy = policy

        def act_p(obs, t, goal_view=None):
            state["ban"] = prior.banned(obs)
            a = act(obs, t, goal_view)
            prior.record(obs, a)
            return a
        agent.act = act_p
    else:
        def act_r(obs, t, goal_view=None):
            allowed = [x for x in (FORWARD, LEFT, RIGHT) if x not in prior.banned(obs)]
            a = int(allowed[agent.rng.integers(0, len(allowed))])
            prior.record(obs, a)
            return a
        agent.act = act_r

    def reset_p():
        prior.reset()
        reset()
    agent.reset = reset_p
    return agent


def parse_arm(arm: str) -> tuple[str, Prior]:
    """AGENT[_FLAGS] -> the agent's kind and a fresh Prior of the flags; a ValueError naming what is wrong."""
    kind, _, flags = arm.partition("_")
    if kind not in ("random", "ours", "blind"):
        raise ValueError(f"arm {arm!r}: the agent must be random, ours or blind")
    return kind, Prior(flags)


def one(run: str, evalset: str, arm: str, seed: int) -> dict:
    import torch

    torch.set_num_threads(1)
    from selfnav.evaluation.agents import PolicyAgent, RandomAgent, run_house
    from selfnav.evaluation.run_eval import agent_cfg, evaluate

    kind, prior = parse_arm(arm)
    agent = RandomAgent(seed) if kind == "random" else PolicyAgent.from_run(run, seed=seed, goal_blind=kind == "blind")
    agent = with_prior(agent, prior, kind != "random")
    t0 = time.time()
    res = evaluate(agent, agent_cfg(run), run_house(run), evalset, seed=seed, quiet=True)
    return {"run": run, "arm": arm, "seed": seed, "spl": res["spl"], "success": res["success"],
            "coverage_m2": res["coverage_m2"], "prior": prior.counts, "eval_s": round(time.time() - t0, 1),
            "goals": [{k: g[k] for k in ("goal", "success", "shortest_m", "walked_m", "steps")} for g in res["goals"]]}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("run")
    ap.add_argument("evalset")
    ap.add_argument("arms", nargs="+")
    ap.add_argument("--seeds", default="0", help="agent seeds, comma-separated (default 0)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", default=None, help="append each result as a JSON line to this file")
    a = ap.parse_args(argv)
    for arm in a.arms:  # refuse a bad arm before any evaluation starts
        try:
            parse_arm(arm)
        except ValueError as e:
            ap.error(str(e))
    jobs = [(arm, int(s)) for s in a.seeds.split(",") for arm in a.arms]
    ctx = multiprocessing.get_context("spawn")
    with cf.ProcessPoolExecutor(max_workers=a.workers, mp_context=ctx) as pool:
        futs = [pool.submit(one, a.run, a.evalset, arm, s) for arm, s in jobs]
        for fut in cf.as_completed(futs):
            r = fut.result()
            line = json.dumps(r)
            if a.out:
                with open(a.out, "a") as f:
                    f.write(line + "\n")
            print(json.dumps({k: v for k, v in r.items() if k != "goals"}), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
