"""Benchmarks that print ratios (never timed tests): `selfnav bench env`."""

from __future__ import annotations

import multiprocessing as mp
import time

import numpy as np


def _walk_actions(n: int, seed: int = 0) -> list[int]:
    return [int(a) for a in np.random.default_rng(seed).choice(3, size=n, p=[0.6, 0.2, 0.2])]


def _step_loop(house, width, height, n, out_q=None, barrier=None):
    import gymnasium as gym

    import actors  # noqa: F401  (registers the env)

    env = gym.make("selfnav/House-v0", house=house, width=width, height=height, max_steps=10**9)
    env.reset(seed=0)
    acts = _walk_actions(n)
    if barrier is not None:
        barrier.wait()
    t = time.perf_counter()
    for a in acts:
        env.step(a)
    dt = time.perf_counter() - t
    env.close()
    if out_q is not None:
        out_q.put(dt)
    return dt


def bench_env(house=0, steps: int = 600, sizes=((160, 120), (64, 64))) -> dict:
    """render_fps (rendering only, the same poses a walk visits), step_fps (full env.step through gym.make),
    their ratio, and the speed-up of two env processes over one."""
    import gymnasium as gym

    import actors  # noqa: F401

    out = {"house": house, "steps": steps}
    for w, h in sizes:
        env = gym.make("selfnav/House-v0", house=house, width=w, height=h, max_steps=10**9)
        env.reset(seed=0)
        base = env.unwrapped
        poses = []
        for a in _walk_actions(steps):
            env.step(a)
            poses.append(base.pose)
        world = base.world
        # warm both paths once, then time them interleaved in halves to share any machine noise
        render_t, step_t = 0.0, 0.0
        env.reset(seed=0)
        acts = _walk_actions(steps)
        for half in (0, 1):
            sl = slice(half * steps // 2, (half + 1) * steps // 2)
            t = time.perf_counter()
            for x, y, z, yaw in poses[sl]:
                world.render(x, y, z, yaw)
            render_t += time.perf_counter() - t
            t = time.perf_counter()
            for a in acts[sl]:
                env.step(a)
            step_t += time.perf_counter() - t
        env.close()
        key = f"{w}x{h}"
        out[key] = {"render_fps": round(steps / render_t, 1), "step_fps": round(steps / step_t, 1),
                    "step_over_render": round(render_t / step_t, 3)}
    w, h = sizes[0]
    single = steps / _step_loop(house, w, h, steps)
    ctx = mp.get_context("spawn")
    q, barrier = ctx.Queue(), ctx.Barrier(2)
    procs = [ctx.Process(target=_step_loop, args=(house, w, h, steps, q, barrier)) for _ in range(2)]
    for pr in procs:
        pr.start()
    times = [q.get(timeout=600) for _ in procs]
    for pr in procs:
        pr.join(timeout=60)
    two = 2 * steps / max(times)
    out["two_process"] = {"size": f"{w}x{h}", "one_process_fps": round(single, 1), "two_process_fps": round(two, 1),
                          "two_process_speedup": round(two / single, 3)}
    return out
