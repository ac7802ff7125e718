"""Does a trained navigator use its goal? Evaluate it as the reproduction did (`runtime/repro_eval.run_job`: the
same checkpoint, eval set, agent seed and env seeds), but with every goal shown the view of the goal half the set
away (`wrong_goals=True`, as `selfnav eval --wrong-goals`); success and SPL are still measured at the true goal.
`--agent-seed S` evaluates with another agent seed instead (a second draw of the same policy), true goals unless
`--wrong` is given too.

    python docs/results/goal_use/goal_use.py runs/repro_cpu4_h1213/house_13 2 supervised_nav ours_dense
    (house folder, training seed, methods; two evaluations at a time, one torch thread each)

Prints one JSON line per method: the reproduction's SPL/success and this evaluation's.
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import json
import multiprocessing
import os
import sys
import time


def one(house_folder: str, seed: int, method: str, agent_seed: int, wrong: bool) -> dict:
    import torch

    torch.set_num_threads(1)
    from selfnav.evaluation.agents import PolicyAgent, run_house
    from selfnav.evaluation.run_eval import evaluate

    folder = os.path.join(house_folder, f"seed_{seed}") if seed else house_folder
    run = os.path.join(folder, method)
    agent = PolicyAgent.from_run(run, seed=agent_seed)
    agent.name = method
    t0 = time.time()
    res = evaluate(agent, agent.cfg, run_house(run), os.path.join(house_folder, "evalset.npz"), quiet=True,
                   wrong_goals=wrong)
    with open(os.path.join(run, "eval.json")) as f:
        repro = json.load(f)
    return {"method": method, "seed": seed, "agent_seed": agent_seed, "wrong_goals": wrong,
            "spl": round(res["spl"], 4), "success": round(res["success"], 4),
            "goals": [[int(r["success"]), round(r["shortest_m"], 2), round(r["walked_m"], 2)] for r in res["goals"]],
            "repro_spl": round(repro["spl"], 4), "repro_success": round(repro["success"], 4),
            "eval_s": round(time.time() - t0, 1)}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("house_folder")
    ap.add_argument("seed", type=int)
    ap.add_argument("methods", nargs="+")
    ap.add_argument("--agent-seed", type=int, default=None, help="default: the training seed, as the reproduction")
    ap.add_argument("--wrong", action="store_true", help="with --agent-seed: wrong goals too")
    a = ap.parse_args()
    agent_seed = a.seed if a.agent_seed is None else a.agent_seed
    wrong = a.agent_seed is None or a.wrong
    ctx = multiprocessing.get_context("spawn")
    with cf.ProcessPoolExecutor(max_workers=2, mp_context=ctx) as pool:
        futs = [pool.submit(one, a.house_folder, a.seed, m, agent_seed, wrong) for m in a.methods]
        for fut in cf.as_completed(futs):
            print(json.dumps(fut.result()), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
