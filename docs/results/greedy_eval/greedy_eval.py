"""Evaluate trained navigators of a reproduction greedily (argmax actions) beside the reproduction's own sampled
evaluation: the same eval set, the same call as `runtime/repro_eval.run_job`, only `greedy=True`.

    python docs/results/greedy_eval/greedy_eval.py runs/repro_cpu3_h910/house_9 1 ours_dense supervised_nav
    (house folder, training seed, methods; two evaluations at a time, one torch thread each)

Prints one JSON line per method: the sampled SPL/success the reproduction wrote and the greedy ones.
"""

from __future__ import annotations

import concurrent.futures as cf
import json
import multiprocessing
import os
import sys
import time


def one(house_folder: str, seed: int, method: str) -> dict:
    import torch

    torch.set_num_threads(1)
    from selfnav.evaluation.agents import PolicyAgent, run_house
    from selfnav.evaluation.run_eval import evaluate

    folder = os.path.join(house_folder, f"seed_{seed}") if seed else house_folder
    run = os.path.join(folder, method)
    house = run_house(run)
    agent = PolicyAgent.from_run(run, seed=seed, greedy=True)  # the seed the reproduction evaluates with
    agent.name = method
    t0 = time.time()
    res = evaluate(agent, agent.cfg, house, os.path.join(house_folder, "evalset.npz"), quiet=True)
    with open(os.path.join(run, "eval.json")) as f:
        sampled = json.load(f)
    return {"method": method, "seed": seed, "greedy": True, "agent_seed": seed,
            "spl": round(res["spl"], 4), "success": round(res["success"], 4),
            "repro_sampled_spl": round(sampled["spl"], 4), "repro_sampled_success": round(sampled["success"], 4),
            "eval_s": round(time.time() - t0, 1)}


def main() -> int:
    house_folder, seed, methods = sys.argv[1], int(sys.argv[2]), sys.argv[3:]
    ctx = multiprocessing.get_context("spawn")
    with cf.ProcessPoolExecutor(max_workers=2, mp_context=ctx) as pool:
        futs = [pool.submit(one, house_folder, seed, m) for m in methods]
        for fut in cf.as_completed(futs):
            print(json.dumps(fut.result()), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
