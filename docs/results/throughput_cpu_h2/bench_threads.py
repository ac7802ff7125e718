"""Two torch processes on 2 cores, by thread count and OpenMP wait policy (session 9).

`python docs/results/throughput_cpu_h2/bench_threads.py [seconds]` (nothing else running). "train" is a stage-1 step
(g forward and backward on 64 views, SGD), "eval" is an evaluation's step (g on one view). Each arm runs its processes
at the same time for the given seconds and prints their steps/s and the ratio to the same process alone.
"""
import json
import os
import subprocess
import sys
import time

SECONDS = float(sys.argv[1]) if len(sys.argv) > 1 and sys.argv[1] != "--worker" else 15.0


def worker(kind: str, threads: int, seconds: float, start_at: float) -> None:
    import torch

    from selfnav.agent.config import preset
    from selfnav.agent.models import build_models

    torch.set_num_threads(threads)
    net = build_models(preset("cpu"))["rnet"]
    opt = torch.optim.SGD(net.parameters(), lr=0.01)
    x = torch.randint(0, 255, (64 if kind == "train" else 1, 64, 64, 3), dtype=torch.uint8)

    def step():
        if kind == "train":
            loss = net.embed(x).pow(2).mean()
            opt.zero_grad()
            loss.backward()
            opt.step()
        else:
            with torch.no_grad():
                net.embed(x)

    for _ in range(3):
        step()
    while time.time() < start_at:
        time.sleep(0.01)
    n, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        step()
        n += 1
    print(json.dumps({"kind": kind, "threads": threads, "steps_per_s": n / (time.perf_counter() - t0)}))


def arm(procs: list[tuple[str, int]], wait_policy: str | None) -> list[dict]:
    env = dict(os.environ)
    env.pop("OMP_WAIT_POLICY", None)
    if wait_policy:
        env["OMP_WAIT_POLICY"] = wait_policy
    start_at = time.time() + 8.0  # after every process has imported torch and built its net
    ps = [subprocess.Popen([sys.executable, __file__, "--worker", k, str(t), str(SECONDS), str(start_at)], env=env,
                           stdout=subprocess.PIPE, text=True) for k, t in procs]
    return [json.loads(p.communicate()[0].strip().splitlines()[-1]) for p in ps]


def main() -> None:
    alone = {}
    for kind, t in (("train", 2), ("train", 1), ("eval", 2), ("eval", 1)):
        alone[(kind, t)] = arm([(kind, t)], None)[0]["steps_per_s"]
        print(f"alone: {kind} {t} thread(s): {alone[(kind, t)]:.1f} steps/s", flush=True)
    arms = [([("train", 2), ("eval", 2)], None), ([("train", 2), ("eval", 2)], "PASSIVE"),
            ([("train", 2), ("eval", 1)], None), ([("train", 2), ("eval", 1)], "PASSIVE"),
            ([("train", 1), ("eval", 1)], None), ([("train", 2), ("train", 2)], None),
            ([("train", 2), ("train", 2)], "PASSIVE"), ([("train", 1), ("train", 1)], None)]
    for procs, policy in arms:
        res = arm(procs, policy)
        parts = ", ".join(f"{r['kind']} {r['threads']}t {r['steps_per_s']:.1f} steps/s "
                          f"({r['steps_per_s'] / alone[(r['kind'], r['threads'])]:.2f} of alone)" for r in res)
        print(f"together, OMP_WAIT_POLICY={policy or 'unset'}: {parts}", flush=True)


if __name__ == "__main__":
    if len(sys.argv) > 1 and sys.argv[1] == "--worker":
        worker(sys.argv[2], int(sys.argv[3]), float(sys.argv[4]), float(sys.argv[5]))
    else:
        main()
