"""`selfnav eval RUN`: coverage and navigation metrics of one trained run (or a baseline) on an eval set."""

from __future__ import annotations

import json
import os

import numpy as np

from selfnav.agent.config import Config
from selfnav.evaluation.agents import PolicyAgent, RandomAgent, run_house
from selfnav.evaluation.episodes import explore_episode, navigation_eval
from selfnav.sim.env import make_env
from selfnav.sim.evalset import EvalSet, make_eval_set
from selfnav.storage.atomic import atomic_write_text
from selfnav.storage.progress import progress_bar


def eval_env(house, cfg: Config):
    st = cfg.stages
    return make_env(house, cfg, max_steps=10 * (st.nav_explore_steps + st.nav_steps) + 10)


def get_eval_set(path: str, env, house, n: int) -> EvalSet:
    if os.path.exists(path):
        es = EvalSet.load(path)
        if str(es.house) != str(house):
            raise ValueError(f"{path} is an eval set for house {es.house}, not {house}")
        world = env.unwrapped.world
        if es.views.shape[1:] != (world.height, world.width, 3) or es.hfov_deg != world.hfov_deg:
            raise ValueError(f"{path} holds views of {es.views.shape[2]}x{es.views.shape[1]} at {es.hfov_deg:g} "
                             f"degrees, the run renders {world.width}x{world.height} at {world.hfov_deg:g}")
        return es
    es = make_eval_set(env, house, n)
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    es.save(path)
    return es


def evaluate(agent, cfg: Config, house, eval_set_path: str, n_goals: int | None = None,
             coverage_episodes: int | None = None, seed: int = 0, quiet: bool = False, navigate: bool = True,
             observer=None, wrong_goals: bool = False) -> dict:
    """Coverage of `coverage_episodes` (default stages.coverage_episodes) exploration episodes and (navigate=True)
    the navigation protocol; observer(env, eval_set) -> an observer of navigation_eval (recordings); wrong_goals:
    the control where each goal is shown another goal's view (`EvalSet.with_wrong_views`, recordings included)."""
    env = eval_env(house, cfg)
    es = get_eval_set(eval_set_path, env, house, n_goals or cfg.stages.eval_goals)
    if wrong_goals:
        es = es.with_wrong_views()
    st = cfg.stages
    coverage_episodes = coverage_episodes or st.coverage_episodes
    covs = [explore_episode(env, agent, st.nav_explore_steps, seed=seed + k)[0] for k in range(coverage_episodes)]
    nav = {}
    if navigate:
        with progress_bar(total=len(es), desc=f"navigate ({getattr(agent, 'name', 'agent')})", unit="goal",
                  disable=quiet) as bar:
            nav = navigation_eval(env, agent, es, st.nav_explore_steps, st.nav_steps, seed=seed, progress=bar,
                                  observer=observer(env, es) if observer is not None else None)
    env.close()
    return {"house": str(house), "preset": cfg.preset, "explore_steps": st.nav_explore_steps, "nav_steps": st.nav_steps,
            "coverage_m2": float(np.mean(covs)), "coverage_m2_episodes": covs, "wrong_goals": wrong_goals, **nav}


def eval_run(run: str, eval_set: str | None = None, n_goals: int | None = None, seed: int = 0,
             random_baseline: bool = False, quiet: bool = False, observer=None, checkpoint: str | None = None,
             goal_blind: bool = False, greedy: bool = False, wrong_goals: bool = False) -> dict:
    """Evaluate the run's final policies (or those of `checkpoint`, e.g. checkpoints/curve_00020.pt), Random, or
    (goal_blind) the run's explorer in the navigation phase too, never shown the goal, on its house; greedy takes
    each policy's most likely action instead of sampling one; wrong_goals shows the navigator, for each goal, the
    view of the goal half the set away (success still measured at its own goal). The result goes to RUN/eval.json
    (eval_random.json, or eval[_<checkpoint name>][_goal_blind][_greedy][_wrong_goals].json)."""
    if random_baseline and (checkpoint is not None or goal_blind or greedy or wrong_goals):
        flag = ("--checkpoint" if checkpoint is not None else "--goal-blind" if goal_blind else
                "--greedy" if greedy else "--wrong-goals")
        raise ValueError(f"--random and {flag} exclude each other: Random has no policy")
    if goal_blind and wrong_goals:
        raise ValueError("--goal-blind and --wrong-goals exclude each other: a goal-blind agent sees no goal")
    agent = RandomAgent(seed) if random_baseline else PolicyAgent.from_run(run, seed=seed, checkpoint=checkpoint,
                                                                          goal_blind=goal_blind, greedy=greedy)
    house = run_house(run)
    res = evaluate(agent, agent_cfg(run), house, eval_set or os.path.join(run, "evalset.npz"), n_goals, seed=seed,
                   quiet=quiet, observer=observer, wrong_goals=wrong_goals)
    res["run"] = run
    res["method"] = "random" if random_baseline else "goal_blind" if goal_blind else "ours"
    res["greedy"] = greedy
    if checkpoint is not None:
        res["checkpoint"] = checkpoint
    stem = "eval" if checkpoint is None else f"eval_{os.path.splitext(os.path.basename(checkpoint))[0]}"
    name = ("eval_random.json" if random_baseline else
            f"{stem}{'_goal_blind' if goal_blind else ''}{'_greedy' if greedy else ''}"
            f"{'_wrong_goals' if wrong_goals else ''}.json")
    atomic_write_text(os.path.join(run, name), json.dumps(res, indent=1))
    return res


def agent_cfg(run: str) -> Config:
    with open(os.path.join(run, "config.json")) as f:
        return Config.from_dict(json.load(f))
