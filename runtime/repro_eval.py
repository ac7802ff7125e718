"""The evaluations of one house and seed of `selfnav reproduce`, run side by side in worker processes.

Every evaluation is independent of the others (its own env, agent and seeds), so they run in a pool of `workers`
spawned processes of one torch thread each, and one at a time on one thread too, so that both give the same numbers
(`tests/test_reproduce.py`). Whether two at once are faster on 2 cores is not measured cleanly yet
(docs/results/repro_cpu2_h78/). Jobs are handed out longest first: the navigation evaluations, then the learning
curves' snapshots, then the coverage-only ones.

A job is a plain tuple (picklable, no open files): ("eval", folder, method) writes <method>/eval.json;
("curve", folder, method, snapshot path) returns one snapshot's SPL and success for <method>/curve.json, which only
the parent writes, so two workers never write one file.
"""

from __future__ import annotations

import concurrent.futures as cf
import json
import multiprocessing
import os
import time

import torch

from selfnav.agent.config import Config
from selfnav.evaluation.agents import PolicyAgent, RandomAgent
from selfnav.evaluation.run_eval import eval_env, evaluate, get_eval_set
from selfnav.evaluation.sptm import load_sptm
from selfnav.storage.atomic import atomic_write_text


def eval_path(folder: str, method: str) -> str:
    return os.path.join(folder, method, "eval.json")


def ensure_eval_set(path: str, house, cfg: Config) -> None:
    """Make the house's eval set at `path` if it is not there yet (as the first evaluation would)."""
    if not os.path.exists(path):
        env = eval_env(house, cfg)
        try:
            get_eval_set(path, env, house, cfg.stages.eval_goals)
        finally:
            env.close()


def run_job(job: tuple, house, base: Config, es_path: str, curve_es_path: str, seed: int,
            navigate_methods: tuple) -> tuple[tuple, dict, float]:
    """One evaluation (in a worker or in the caller): (job, its result, its wall-clock seconds)."""
    t0 = time.time()
    kind, folder, name = job[:3]
    if kind == "eval":
        if name == "random":
            agent, cfg = RandomAgent(seed), base
        elif name == "sptm":
            agent, cfg = load_sptm(os.path.join(folder, "sptm", "sptm.pt"), seed=seed), base
        elif name in ("goal_blind", "wrong_goals"):  # the reference rows: ours_dense's policies, another way
            agent = PolicyAgent.from_run(os.path.join(folder, "ours_dense"), seed=seed,
                                         goal_blind=name == "goal_blind")
            agent.name, cfg = name, agent.cfg
        else:
            agent = PolicyAgent.from_run(os.path.join(folder, name), seed=seed)
            agent.name, cfg = name, agent.cfg
        # exploration-only runs are measured by coverage alone
        res = evaluate(agent, cfg, house, es_path, quiet=True, navigate=name in navigate_methods,
                       wrong_goals=name == "wrong_goals")
        res["eval_s"] = round(time.time() - t0, 1)
        atomic_write_text(eval_path(folder, name), json.dumps(res, indent=1))
    elif kind == "curve":
        agent = PolicyAgent.from_run(os.path.join(folder, name), seed=seed, checkpoint=job[3])
        full = evaluate(agent, agent.cfg, house, curve_es_path, coverage_episodes=1, seed=seed, quiet=True)
        res = {"spl": full["spl"], "success": full["success"], "eval_s": round(time.time() - t0, 1)}
    else:
        raise ValueError(f"unknown evaluation job {job!r}")
    return job, res, time.time() - t0


def _one_thread():
    torch.set_num_threads(1)


def run_jobs(jobs: list[tuple], workers: int, done, **context):
    """Run every job (workers > 1: in that many spawned one-thread processes; 1: here on one thread, one after
    another) and call done(job, result, seconds) in the caller as each one finishes. An error in a job is raised
    here once the jobs already running have finished (their results are kept)."""
    if workers <= 1 or len(jobs) <= 1:
        threads = torch.get_num_threads()
        torch.set_num_threads(1)  # as in a worker: the same numbers either way
        try:
            for job in jobs:
                done(*run_job(job, **context))
        finally:
            torch.set_num_threads(threads)
        return
    ctx = multiprocessing.get_context("spawn")  # no forked copy of the parent's torch threads or open sessions
    with cf.ProcessPoolExecutor(max_workers=min(workers, len(jobs)), mp_context=ctx, initializer=_one_thread) as pool:
        futures = [pool.submit(run_job, job, **context) for job in jobs]
        error = None
        for fut in cf.as_completed(futures):
            try:
                done(*fut.result())
            except Exception as e:  # noqa: BLE001 - the others' results are still written before it is raised
                error = error or e
                for f in futures:
                    f.cancel()
        if error is not None:
            raise error

