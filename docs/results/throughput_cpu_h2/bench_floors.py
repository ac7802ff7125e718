"""The two floors `selfnav bench system` divides a stage's steps/s by, alone (session 39), so that stage arms run
without a full training run can be put against them on the same host:

    python docs/results/throughput_cpu_h2/bench_floors.py [house] [steps] [rounds]   # nothing else running

prints one JSON line per round: the summed steps/s of 2 processes that only step the cpu preset's envs at random
(`env_steps_per_s`, issue 12's target is 0.45 of it) and of 2 that also run g on the views (`env_and_g_steps_per_s`).
"""
import json
import sys

from selfnav.agent.config import preset
from selfnav.runtime.bench_system import env_and_g_sps


def main() -> None:
    house = sys.argv[1] if len(sys.argv) > 1 else "2"
    steps = int(sys.argv[2]) if len(sys.argv) > 2 else 600
    per_process = steps * preset("cpu").runtime.envs_per_actor  # each process steps an actor's envs
    for _ in range(int(sys.argv[3]) if len(sys.argv) > 3 else 2):
        env = env_and_g_sps("cpu", house, steps=steps, with_g=False)
        both = env_and_g_sps("cpu", house, steps=steps)
        print(json.dumps({"house": house, "steps_per_process": per_process, "env_steps_per_s": round(env, 1),
                          "env_and_g_steps_per_s": round(both, 1)}), flush=True)


if __name__ == "__main__":
    main()
