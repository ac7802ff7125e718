"""The exploration stage end to end under different splits of the 2 cores (session 9), and with eager g (session 35).

`python docs/results/throughput_cpu_h2/bench_stage_arms.py [updates] [arm ...]` (nothing else running) trains the
exploration stage of the cpu preset on house 2 for `updates` PPO updates (default 25) from the R of
runs/enc_paper_h2, once per arm, and prints each arm's env steps/s between its 5th and last update (collection and
PPO together) and the median update time. The arms differ in actors, envs per actor, the learner's torch threads,
episodes per batch, the OpenMP wait policy and how actors run g; runs go to runs/arms_<name>. ARMS_INIT and
ARMS_HOUSE name another checkpoint (its R) and house; ARMS_STAGE=navigate times the navigation stage instead, from
the checkpoint's exploration policy (session 42). Since session 9 `selfnav train` gives the learner 1 thread
in the PPO stages on 2 cores whatever --threads says (`runs.ppo_threads`), so the t2 arms run as t1 there.
"""
import json
import os
import statistics
import subprocess
import sys

ARMS = {  # name: (actors, envs per actor, learner threads, episodes per batch, OMP_WAIT_POLICY[, --set ...])
    "2x2_t2": (2, 2, 2, 4, None),  # the cpu preset as it ran in session 9
    "2x2_t1": (2, 2, 1, 4, None),  # the cpu preset since session 9 (g optimised since session 35)
    "2x2_t2_passive": (2, 2, 2, 4, "PASSIVE"),
    "1x4_t2": (1, 4, 2, 4, None),
    "1x4_t1": (1, 4, 1, 4, None),
    "2x4_t1_b8": (2, 4, 1, 8, None),
    "2x4_t1_b4": (2, 4, 1, 4, None),  # session 39: the preset's batches, 8 episodes in flight instead of 4
    "2x2_t1_eager_g": (2, 2, 1, 4, None, "runtime.inference_g=false"),  # g as before session 35
    "2x2_t1_eager_cnn": (2, 2, 1, 4, None, "runtime.inference_cnn=false"),  # the policy CNN as before session 42
}


def run_arm(name: str, updates: int) -> dict:
    actors, envs, threads, batch, policy, *sets = ARMS[name]
    init = os.environ.get("ARMS_INIT", "runs/enc_paper_h2/checkpoints/final.pt")
    house = os.environ.get("ARMS_HOUSE", "2")
    stage = os.environ.get("ARMS_STAGE", "explore")
    out = f"runs/arms_{name}"
    env = {k: v for k, v in os.environ.items() if k != "OMP_WAIT_POLICY"}
    if policy:
        env["OMP_WAIT_POLICY"] = policy
    cmd = [sys.executable, "-m", "selfnav", "train", "--preset", "cpu", "--house", house, "--actors", str(actors),
           "--threads", str(threads), "--out", out, "--no-progress",
           "--init-from", init, "--init-stage", stage,
           "--set", f"stages.explore_updates={updates if stage == 'explore' else 1}",
           "--set", f"stages.navigate_updates={updates if stage == 'navigate' else 0}",
           "--set", f"runtime.envs_per_actor={envs}", "--set", f"ppo.episodes_per_batch={batch}"]
    for kv in sets:
        cmd += ["--set", kv]
    subprocess.run(["rm", "-rf", out], check=True)
    subprocess.run(cmd, env=env, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    with open(os.path.join(out, "metrics.jsonl")) as f:
        rows = [json.loads(line) for line in f if f'"stage": "{stage}"' in line]
    a, b = rows[4], rows[-1]
    return {"arm": name, "stage": stage, "actors": actors, "envs_per_actor": envs, "learner_threads": threads,
            "episodes_per_batch": batch, "omp_wait_policy": policy or "unset", "updates": len(rows),
            "steps_per_s": round((b["env_steps"] - a["env_steps"]) / (b["time"] - a["time"]), 1),
            "update_s_median": round(statistics.median(r["time/update_s"] for r in rows[4:]), 2),
            "policy_lag_mean": round(statistics.mean(r["policy_lag"] for r in rows[4:]), 2),
            "stale_fraction": round(sum(r["stale_steps"] for r in rows[4:])
                                    / max(1, sum(r["stale_steps"] + r["batch_steps"] for r in rows[4:])), 3)}


def main() -> None:
    updates = int(sys.argv[1]) if len(sys.argv) > 1 else 25
    for name in sys.argv[2:] or list(ARMS):
        print(json.dumps(run_arm(name, updates)), flush=True)


if __name__ == "__main__":
    main()
