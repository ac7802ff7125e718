"""Where a trained explorer's views render slowly: RUN's exploration policy walks EPISODES episodes of 300 steps
from the entrance (the evaluation's env and protocol), and every render slower than 0.2 s is printed with the
agent's pose. Session 53 found one of 200 s on the 120-degree base of house 2.

    python docs/results/fov_h2/render_stall.py RUN [EPISODES] [SECONDS]
"""
import sys
import time

from selfnav.evaluation.agents import PolicyAgent, run_house
from selfnav.evaluation.run_eval import agent_cfg, eval_env


def main(run, episodes=20, budget=240.0):
    agent = PolicyAgent.from_run(run, seed=3)
    cfg = agent_cfg(run)
    env = eval_env(run_house(run), cfg)
    base = env.unwrapped
    render = base.world.render
    slow = []

    def timed(*a, **k):
        t = time.perf_counter()
        out = render(*a, **k)
        dt = time.perf_counter() - t
        if dt > 0.2:
            slow.append((dt, base.state, base.yaw))
            print(f"slow render {dt:.2f} s at {base.state} yaw {base.yaw:.3f}", flush=True)
        return out

    base.world.render = timed
    t0 = time.monotonic()
    for ep in range(episodes):
        obs, _ = env.reset(seed=ep)
        agent.reset()
        for t in range(300):
            obs, *_ = env.step(agent.act(obs, t))
        print(f"episode {ep}: {len(slow)} slow renders so far, {time.monotonic() - t0:.0f} s", flush=True)
        if time.monotonic() - t0 > budget:
            break
    env.close()


if __name__ == "__main__":
    main(sys.argv[1], int(sys.argv[2]) if len(sys.argv) > 2 else 20, float(sys.argv[3]) if len(sys.argv) > 3 else 240.0)
