"""One PPO update of the cpu preset's exploration policy alone, on one torch thread (session 39):

    python docs/results/throughput_cpu_h2/bench_ppo_update.py [updates] [memory entries]   # nothing else running

builds the policy, a synthetic batch of the preset's shape (4 episodes of 300 steps, random views, `memory entries`
SMB entries per episode, default 60) and prints the median wall time of `updates` updates (default 5) after one
untimed one. Run it under two PYTHONPATHs (two worktrees) to compare code.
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
    torch.set_num_threads(1)
    cfg = preset("cpu")
    rnet = ReachabilityNet(cfg.rnet.g_width, cfg.rnet.f_hidden).eval()
    pol = make_policy("explore", cfg, rnet.feat_dim)
    E, T = cfg.ppo.episodes_per_batch, cfg.ppo.episode_len
    batch = synthetic_ppo_batch(cfg, E, T, J, rnet.feat_dim, torch.Generator().manual_seed(0))
    opt, sched = make_optimizer(pol.parameters(), cfg.ppo)
    times = []
    for i in range(updates + 1):
        t0 = time.perf_counter()
        ppo_update(pol, opt, sched, batch, cfg.ppo, moments=RunningMoments())
        if i:
            times.append(time.perf_counter() - t0)
    print(json.dumps({"steps": E * T, "memory_entries": J, "epochs": cfg.ppo.epochs, "minibatches": cfg.ppo.minibatches,
                      "update_s_median": round(statistics.median(times), 3), "update_s": [round(t, 3) for t in times]}))


if __name__ == "__main__":
    main()
