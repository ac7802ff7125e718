"""A run's navigation evaluated after an exploration phase of another length (session 30):
python docs/results/nav_dev_h2/explore_len.py RUN EVAL_SET STEPS [--random]

The paper explores 1000 steps before each navigation episode (section 4.3); the cpu preset 300, which covers about
a third of a 5-room house. This scores RUN's agent (or Random, on RUN's house) on EVAL_SET with
stages.nav_explore_steps = STEPS and nothing else changed, into RUN/eval_x<STEPS>.json (eval_random_x<STEPS>.json),
the same fields as `selfnav eval --json`."""

import json
import os
import sys

from selfnav.evaluation.agents import PolicyAgent, RandomAgent, run_house
from selfnav.evaluation.run_eval import agent_cfg, evaluate
from selfnav.storage.atomic import atomic_write_text


def main(run, eval_set, steps, random=False):
    cfg = agent_cfg(run)
    cfg.stages.nav_explore_steps = int(steps)
    agent = RandomAgent(0) if random else PolicyAgent.from_run(run)
    res = evaluate(agent, cfg, run_house(run), eval_set, quiet=True)
    res.update(run=run, method="random" if random else "ours", greedy=False)
    out = os.path.join(run, f"eval{'_random' if random else ''}_x{int(steps)}.json")
    atomic_write_text(out, json.dumps(res, indent=1))
    print(out, f"SPL {100 * res['spl']:.1f} success {100 * res['success']:.0f} coverage {res['coverage_m2']:.1f} m2")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2], sys.argv[3], "--random" in sys.argv[4:])
