"""One PPO update of the cpu preset's exploration policy alone, on one torch thread (session 39):

    python docs/results/throughput_cpu_h2/bench_ppo_update.py [updates] [memory entries] [explore|navigate]

(nothing else running) builds the stage's policy, a synthetic batch of the preset's shape (4 episodes of 300 steps,
random views, `memory entries` SMB entries per episode, default 60; for navigate, 4 goal views per episode) and
prints the median wall time of `updates` updates (default 5) after one untimed one, with the stage's PPO settings.
Run it under two PYTHONPATHs (two worktrees) to compare code.
"""
import json
import statistics
import sys
import time

import torch

from selfnav.agent.config import preset
from selfnav.agent.models import make_policy
from selfnav.agent.nets import ReachabilityNet
from selfnav.learner.ppo import RunningMoments, make_optimizer, ppo_update
from selfnav.runtime.bench import synthetic_ppo_batch


def main() -> None:
    updates = int(sys.argv[1]) if len(sys.argv) > 1 else 5
    J = int(sys.argv[2]) if len(sys.argv) > 2 else 60
    stage = sys.argv[3] if len(sys.argv) > 3 else "explore"
    torch.set_num_threads(1)
    cfg = preset("cpu")
    rnet = ReachabilityNet(cfg.rnet.g_width, cfg.rnet.f_hidden).eval()
    pol = make_policy(stage, cfg, rnet.feat_dim)
    E, T = cfg.ppo.episodes_per_batch, cfg.ppo.episode_len
    batch = synthetic_ppo_batch(cfg, E, T, J, rnet.feat_dim, torch.Generator().manual_seed(0),
                                goals=4 if stage == "navigate" else 0)
    pc = cfg.ppo.for_stage(stage)
    opt, sched = make_optimizer(pol.parameters(), pc)
    times = []
    for i in range(updates + 1):
        t0 = time.perf_counter()
        ppo_update(pol, opt, sched, batch, pc, moments=RunningMoments())
        if i:
            times.append(time.perf_counter() - t0)
    print(json.dumps({"stage": stage, "steps": E * T, "memory_entries": J, "epochs": pc.epochs,
                      "minibatches": pc.minibatches,
                      "update_s_median": round(statistics.median(times), 3), "update_s": [round(t, 3) for t in times]}))


if __name__ == "__main__":
    main()
