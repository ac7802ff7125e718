"""Session 56: the environment alone and the environment with g (an actor's floor of work per step) at 90 and 120
degrees on house 14, the cpu preset otherwise, the two angles alternated `--rounds` times on the same host (two
processes, one thread each, as `selfnav bench system`'s env-alone figure). Prints each round and the 120/90 ratios."""
import argparse
import json

import numpy as np

from selfnav.runtime.bench_system import env_and_g_sps


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--house", default="14")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--steps", type=int, default=600, help="steps per env per process")
    args = ap.parse_args()
    res = {(fov, g): [] for fov in (90, 120) for g in (False, True)}
    for r in range(args.rounds):
        for g in (False, True):
            for fov in ((90, 120) if r % 2 == 0 else (120, 90)):
                sps = env_and_g_sps("cpu", args.house, procs=2, steps=args.steps, with_g=g,
                                    overrides=(f"env.hfov_deg={fov}",))
                res[(fov, g)].append(sps)
                print(f"round {r} {'env+g' if g else 'env  '} {fov:3d} degrees: {sps:7.1f} steps/s", flush=True)
    out = {}
    for g in (False, True):
        a, b = np.array(res[(90, g)]), np.array(res[(120, g)])
        name = "env_and_g" if g else "env_alone"
        out[name] = {"90": [round(float(x), 1) for x in a], "120": [round(float(x), 1) for x in b],
                     "ratio_120_over_90": [round(float(x), 3) for x in b / a],
                     "mean_ratio": round(float((b / a).mean()), 3)}
        print(f"{name}: 120/90 per round {out[name]['ratio_120_over_90']}, mean {out[name]['mean_ratio']}")
    print(json.dumps(out))


if __name__ == "__main__":  # env_and_g_sps spawns its loops: they import this file
    main()
