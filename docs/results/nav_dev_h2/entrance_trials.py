"""Trials from the entrance: for each chosen eval-set goal, N fresh episodes that start at the house's entrance and
navigate straight to it (no exploration phase), within a step budget; success within 1 m (true distance) and SPL.
The test of session 14's one-goal diagnostic (stages.train_goals, stages.nav_respawn), for a run and for Random.

    python docs/results/nav_dev_h2/entrance_trials.py RUN --eval-set ES --goals 2 [--goals 1-10] [--trials 20]
        [--steps 300] [--random] [--goal-blind] [--wrong-goals] [--json OUT]

--wrong-goals shows each goal g the view of goal (g + N/2) mod N of the N in the set (`EvalSet.with_wrong_views`,
as `selfnav eval --wrong-goals`); success and SPL are still measured at goal g. --goal-blind walks with the run's
exploration policy, never shown the goal (`PolicyAgent`'s goal_blind, as `selfnav eval --goal-blind`).
"""

from __future__ import annotations

import argparse
import json
import math
import sys

import numpy as np

from selfnav.evaluation.agents import PolicyAgent, RandomAgent
from selfnav.evaluation.episodes import SUCCESS_RADIUS
from selfnav.evaluation.metrics import goal_columns, spl_terms, standard_error, success_rate
from selfnav.evaluation.run_eval import agent_cfg, eval_env
from selfnav.sim.evalset import EvalSet


def goal_indices(text: str) -> list[int]:
    lo, _, hi = text.partition("-")
    return list(range(int(lo), int(hi) + 1)) if hi else [int(lo)]


def trial(env, agent, goal, view, steps: int, seed: int) -> dict:
    obs, _ = env.reset(seed=seed)
    agent.reset()
    base, geo = env.unwrapped, env.unwrapped.geometry
    field = geo.distance_field(geo.state_node(goal))
    dist = lambda: float(field[geo.state_node(base.state)])  # noqa: E731
    start_d, walked, used = dist(), 0.0, 0
    reached = start_d <= SUCCESS_RADIUS
    while not reached and used < steps:
        x0, y0 = base.state.x, base.state.y
        obs, *_ = env.step(agent.act(obs, used, view))
        used += 1
        walked += math.hypot(base.state.x - x0, base.state.y - y0)
        reached = dist() <= SUCCESS_RADIUS
    return {"success": bool(reached), "shortest_m": start_d, "walked_m": walked, "steps": used}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("run")
    ap.add_argument("--eval-set", required=True)
    ap.add_argument("--goals", action="append", required=True, help="an index or a range a-b (repeatable)")
    ap.add_argument("--trials", type=int, default=20)
    ap.add_argument("--steps", type=int, default=300)
    ap.add_argument("--random", action="store_true", help="the Random agent instead of the run's policies")
    ap.add_argument("--goal-blind", action="store_true", help="the run's explorer, never shown the goal")
    ap.add_argument("--wrong-goals", action="store_true", help="show each goal another goal's view (a control)")
    ap.add_argument("--json", default=None)
    a = ap.parse_args(argv)
    cfg = agent_cfg(a.run)
    es = EvalSet.load(a.eval_set)
    env = eval_env(es.house, cfg)
    agent = RandomAgent(0) if a.random else PolicyAgent.from_run(a.run, seed=0, goal_blind=a.goal_blind)
    goals = sorted({k for g in a.goals for k in goal_indices(g)})
    shown = es.with_wrong_views() if a.wrong_goals else es
    rows = {k: [trial(env, agent, es.states[k], shown.views[k], a.steps, seed=1000 * k + i) for i in range(a.trials)]
            for k in goals}
    per_goal = {k: {"success": success_rate(goal_columns(v)[0]), "spl": float(np.mean(spl_terms(*goal_columns(v)))),
                    "steps": float(np.mean([r["steps"] for r in v])), "shortest_m": v[0]["shortest_m"]}
                for k, v in rows.items()}
    flat = [r for v in rows.values() for r in v]
    terms = spl_terms(*goal_columns(flat))  # the evaluation's SPL, one term per trial
    res = {"run": a.run, "agent": "random" if a.random else "goal_blind" if a.goal_blind else "run",
           "trials_per_goal": a.trials, "steps": a.steps, "wrong_goals": a.wrong_goals,
           "success": success_rate(goal_columns(flat)[0]), "spl": float(np.mean(terms)),
           "spl_se": standard_error(terms), "per_goal": per_goal}
    if a.json:
        with open(a.json, "w") as f:
            json.dump(res, f, indent=1)
    print(json.dumps({k: v for k, v in res.items() if k != "per_goal"}))
    for k, v in per_goal.items():
        print(f"goal {k} ({v['shortest_m']:.1f} m): success {v['success']:.2f}  SPL {v['spl']:.3f}  "
              f"steps {v['steps']:.0f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
