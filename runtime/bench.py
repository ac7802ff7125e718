"""Benchmarks that print ratios (never timed tests): `selfnav bench env`."""

from __future__ import annotations

import multiprocessing as mp
import time

import numpy as np
import torch

import selfnav.sim  # noqa: F401  (registers selfnav/House-v0)
from selfnav.agent.config import preset
from selfnav.agent.memory import SceneMemory
from selfnav.agent.nets import InferenceG, ReachabilityNet, make_policy
from selfnav.learner.ppo import RunningMoments, make_optimizer, ppo_update
from selfnav.runtime.child import gather


def _walk_actions(n: int, seed: int = 0) -> list[int]:
    return [int(a) for a in np.random.default_rng(seed).choice(3, size=n, p=[0.6, 0.2, 0.2])]


def _step_loop(house, width, height, n, out_q=None, barrier=None):
    import gymnasium as gym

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
    times = gather(procs, q, "bench env's two-process loop")
    for pr in procs:
        pr.join(timeout=60)
    two = 2 * steps / max(times)
    out["two_process"] = {"size": f"{w}x{h}", "one_process_fps": round(single, 1), "two_process_fps": round(two, 1),
                          "two_process_speedup": round(two / single, 3)}
    return out


def _speedup(eager, fast, inputs: dict, repeats: int) -> dict:
    """eager's time over fast's per call, for each key's input arguments: medians of 5 alternating rounds of `repeats`
    calls (no grad)."""
    out = {}
    with torch.no_grad():
        for key, args in inputs.items():
            fast(*args)  # warm-up: an optimised copy is built on its first call
            eager(*args)
            times = {eager: [], fast: []}
            for _ in range(5):
                for fn in (eager, fast):
                    t0 = time.perf_counter()
                    for _ in range(repeats):
                        fn(*args)
                    times[fn].append(time.perf_counter() - t0)
            out[key] = round(float(np.median(times[eager]) / np.median(times[fast])), 3)
    return out


def _with_eager_cnn(policy):
    """policy's forward with its CNN run eagerly (its FrozenCopy switched off for the call)."""
    def call(*args):
        frozen = policy.cnn.frozen
        was, frozen.enabled = frozen.enabled, False
        try:
            return policy(*args)
        finally:
            frozen.enabled = was
    return call


def _policy_speedup(cfg, mem_dim: int, obs: np.ndarray, repeats: int) -> dict:
    """Each SMB policy's step with its CNN eager over the step as it acts (runtime.inference_cnn), at one env and at
    an actor's batch, against 100 SMB entries; the navigation policy runs the CNN on the view and on the goal."""
    out = {}
    for kind in ("explore", "navigate"):
        pol = make_policy(kind, cfg, mem_dim).eval()
        inputs = {}
        for b in (1, cfg.runtime.envs_per_actor):
            x = torch.from_numpy(np.stack([obs] * b))[:, None]
            mem, steps = torch.randn(b, 100, mem_dim), torch.arange(100).repeat(b, 1)
            inputs[f"batch_{b}"] = (x, torch.full((b, 1), 100), mem, steps) + ((x,) if kind == "navigate" else ())
        out[kind] = _speedup(_with_eager_cnn(pol), pol, inputs, repeats)
    return out


def synthetic_ppo_batch(cfg, E: int, T: int, J: int, feat_dim: int, generator=None, goals: int = 0) -> dict:
    """A PPO batch of cfg's view size for timing: E episodes of T steps with random views, actions and rewards, and J
    SMB entries per episode spread evenly over the steps (learner.ppo's batch layout); with goals > 0, a navigation
    batch whose episodes each pursue that many goal views in turn."""
    e = cfg.env
    batch = {"obs": torch.randint(0, 255, (E, T, e.height, e.width, 3), dtype=torch.uint8, generator=generator),
            "actions": torch.randint(0, 3, (E, T), generator=generator), "logp": torch.full((E, T), -1.0986),
            "values": torch.zeros(E, T), "rewards": torch.rand(E, T, generator=generator),
            "dones": torch.zeros(E, T, dtype=torch.bool), "valid": torch.ones(E, T, dtype=torch.bool),
            "t": torch.arange(T).repeat(E, 1), "last_value": torch.zeros(E),
            "mem": torch.randn(E, J, feat_dim, generator=generator),
            "mem_step": (torch.arange(J) * max(1, T // J)).repeat(E, 1)}
    if goals:
        batch["goal_images"] = torch.randint(0, 255, (E, goals, e.height, e.width, 3), dtype=torch.uint8,
                                             generator=generator)
        batch["goal_id"] = (torch.arange(T) * goals // T).repeat(E, 1)
    return batch


def bench_agent(presets=("tiny", "cpu", "paper"), repeats: int = 30, threads: int = 1) -> dict:
    """Per preset: steps/s of one actor step (g as the agent runs it, novelty against 100 and 500 entries, policy)
    with each part's share; `g_inference_speedup`, eager g's time over the agent's (`nets.InferenceG`) at one view
    and at an actor's batch (runtime.envs_per_actor), alternating the two; `policy_cnn_inference_speedup`, each SMB
    policy's step with an eager CNN over the step as it acts (its `nets.FrozenCopy`), the same way; and learner
    samples/s of one PPO update on a batch of the preset's episode length."""
    torch.set_num_threads(threads)
    out = {"threads": threads}
    for name in presets:
        cfg = preset(name)
        e = cfg.env
        rnet = ReachabilityNet(cfg.rnet.g_width, cfg.rnet.f_hidden).eval()
        pol = make_policy("explore", cfg, rnet.feat_dim).eval()
        obs = np.random.default_rng(0).integers(0, 255, (e.height, e.width, 3), dtype=np.uint8)
        x = torch.from_numpy(obs)[None]
        embed = InferenceG(rnet, cfg.runtime.inference_g)
        res = {"g_inference_speedup": _speedup(rnet.embed, embed, {
            f"batch_{b}": (torch.from_numpy(np.stack([obs] * b)),) for b in (1, cfg.runtime.envs_per_actor)}, repeats)}
        if cfg.runtime.inference_cnn:
            res["policy_cnn_inference_speedup"] = _policy_speedup(cfg, rnet.feat_dim, obs, repeats)
        for size in (100, 500):
            mem = SceneMemory(rnet, tau=1.0, capacity=max(size, cfg.memory.capacity), obs_shape=obs.shape)
            with torch.no_grad():
                g = embed(x)[0]
                for t in range(size):  # tau = 1 admits everything: a memory of exactly `size` entries
                    mem.step(g + 0.01 * t, obs, t)
            mfeat, msteps = mem.export()
            mf, ms = torch.from_numpy(mfeat)[None], torch.from_numpy(msteps)[None]
            tg = tn = tp = 0.0
            with torch.no_grad():
                for _ in range(repeats):
                    t0 = time.perf_counter()
                    g = embed(x)[0]
                    t1 = time.perf_counter()
                    mem.reach_probs(g).max()
                    t2 = time.perf_counter()
                    pol(x[None], torch.tensor([[size]]), mf, ms)
                    t3 = time.perf_counter()
                    tg, tn, tp = tg + t1 - t0, tn + t2 - t1, tp + t3 - t2
            total = tg + tn + tp
            res[f"memory_{size}"] = {"actor_steps_per_s": round(repeats / total, 1),
                                     "share_g": round(tg / total, 3), "share_novelty": round(tn / total, 3),
                                     "share_policy": round(tp / total, 3)}
        E, T = 2, min(cfg.ppo.episode_len, 100)
        batch = synthetic_ppo_batch(cfg, E, T, 100, rnet.feat_dim)
        pc = cfg.ppo
        pc.epochs, pc.minibatches = 1, 1
        opt, sched = make_optimizer(pol.parameters(), pc)
        t0 = time.perf_counter()
        ppo_update(pol, opt, sched, batch, pc, moments=RunningMoments())  # (used only if ppo.adv_norm=running)
        res["learner_samples_per_s"] = round(E * T / (time.perf_counter() - t0), 1)
        out[name] = res
    return out
