"""An evaluation's wall time with the agent's optimised g (`nets.InferenceG`) against eager g (session 35).

`python docs/results/throughput_cpu_h2/bench_eval_g.py RUN [goals] [rounds]` (nothing else running, one torch thread)
evaluates RUN's final policies as `selfnav eval` does, on a fresh eval set of `goals` goals (default 10) of RUN's house
written to a temporary folder (RUN is not written to), with one coverage episode, alternating the two arms `rounds`
times (default 2). Prints one JSON line per evaluation (arm, seconds, SPL, success) and the ratio of the medians.
"""
import json
import os
import statistics
import sys
import tempfile
import time

import torch

from selfnav.agent.config import Config
from selfnav.evaluation.agents import PolicyAgent, run_house
from selfnav.evaluation.run_eval import agent_cfg, eval_env, evaluate, get_eval_set


def main() -> None:
    run = sys.argv[1]
    goals = int(sys.argv[2]) if len(sys.argv) > 2 else 10
    rounds = int(sys.argv[3]) if len(sys.argv) > 3 else 2
    torch.set_num_threads(1)
    cfg: Config = agent_cfg(run)
    house = run_house(run)
    times = {True: [], False: []}
    with tempfile.TemporaryDirectory() as tmp:
        es_path = os.path.join(tmp, "evalset.npz")
        env = eval_env(house, cfg)
        get_eval_set(es_path, env, house, goals)
        env.close()
        for _ in range(rounds):
            for inference in (True, False):
                agent = PolicyAgent.from_run(run, seed=0)
                agent.step.g_net.enabled = inference
                t0 = time.perf_counter()
                res = evaluate(agent, cfg, house, es_path, coverage_episodes=1, quiet=True)
                dt = time.perf_counter() - t0
                times[inference].append(dt)
                print(json.dumps({"arm": "inference_g" if inference else "eager_g", "s": round(dt, 1),
                                  "spl": round(res["spl"], 4), "success": round(res["success"], 4)}), flush=True)
    print(json.dumps({"eager_over_inference": round(statistics.median(times[False]) /
                                                    statistics.median(times[True]), 3)}))


if __name__ == "__main__":
    main()
