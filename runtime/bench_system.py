"""`selfnav bench system`: throughput of the real pipeline, as ratios.

- stage-1 collection: env steps/s received by a learner that only receives, in debug mode and with 1 and 2 actor
  processes over Zenoh on loopback;
- the exploration and navigation stages end to end (collection and PPO together), from a `selfnav train` run's
  metrics, each over what the env alone and the env and g alone allow on the same cores (2 processes that only
  step, or step and embed; issue 12's target is 0.45 of the env alone);
- weight broadcast latency: encode, publish, receive, decode and load the exploration policy's weights.
"""

from __future__ import annotations

import json
import multiprocessing as mp
import os
import subprocess
import tempfile
import threading
import time

import numpy as np

from selfnav.actors.core import ActorCore
from selfnav.agent.config import Config, apply_overrides, preset as make_preset
from selfnav.agent.models import build_models, load_arrays
from selfnav.agent.nets import InferenceG
from selfnav.learner.core import LearnerCore
from selfnav.protocol import keys
from selfnav.protocol.codec import decode, encode
from selfnav.protocol.transport import InProcBus, InProcTransport, ZenohSettings, ZenohTransport
from selfnav.runtime.child import gather, selfnav_argv, selfnav_env
from selfnav.runtime.runs import free_endpoint
from selfnav.runtime.workers import ActorWorker, LearnerWorker
from selfnav.sim.env import make_env

WARMUP_S = 6.0


def bench_config(preset: str, overrides=()) -> Config:
    """The preset with SECTION.FIELD=VALUE items applied, as `--set` does (a bad item raises ValueError naming it)."""
    return apply_overrides(make_preset(preset), list(overrides))


def _set_args(overrides) -> list[str]:
    return [a for o in overrides for a in ("--set", o)]


def _walk_cfg_args(preset: str, house: str, overrides=()) -> list[str]:
    return ["--preset", preset, "--house", house, *_set_args(overrides), "--set", "rnet.walk_len=1000000", "--set",
            "rnet.n_walks=1000"]


def collect_debug(cfg: Config, house, window: float) -> float:
    bus = InProcBus()
    with tempfile.TemporaryDirectory() as out:
        core = LearnerCore(cfg, "bench", out, log=lambda s: None)
        learner = LearnerWorker(InProcTransport(bus), core, log=lambda s: None)
        actor = ActorWorker(InProcTransport(bus), ActorCore(cfg, house, "bench", "a0"), threaded_send=False,
                            log=lambda s: None)
        t_end = time.monotonic() + WARMUP_S
        while time.monotonic() < t_end:
            actor.tick()
            learner.poll()
        s0, t0 = core.counters["env_steps"], time.monotonic()
        while time.monotonic() - t0 < window:
            actor.tick()
            learner.poll()
        return (core.counters["env_steps"] - s0) / (time.monotonic() - t0)


def collect_zenoh(preset: str, house: str, n_actors: int, window: float, overrides=()) -> float:
    ep = free_endpoint()
    t = ZenohTransport(ZenohSettings(listen=[ep]))
    lock, log = threading.Lock(), []

    def on(key, payload):
        n = len(decode(payload).arrays["t"])
        with lock:
            log.append((time.monotonic(), n))

    t.subscribe(keys.all_of("bench", "walk"), on)
    procs = [subprocess.Popen(selfnav_argv("actor", *_walk_cfg_args(preset, house, overrides), "--run", "bench",
                                           "--id", f"a{i}", "--connect", ep, "--seed", str(i + 1)),
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=selfnav_env())
             for i in range(n_actors)]
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline:  # warm-up counts from the first message of the last actor to start
            with lock:
                if len(log) >= n_actors:
                    break
            time.sleep(0.1)
        time.sleep(WARMUP_S)
        t0 = time.monotonic()
        time.sleep(window)
        t1 = time.monotonic()
        with lock:
            steps = sum(n for ts, n in log if t0 <= ts < t1)
        return steps / (t1 - t0)
    finally:
        for p in procs:
            p.terminate()
        for p in procs:
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()
        t.close()


def broadcast_latency(cfg: Config, n: int = 20) -> dict:
    ep = free_endpoint()
    a, b = ZenohTransport(ZenohSettings(listen=[ep])), ZenohTransport(ZenohSettings(connect=[ep]))
    target = build_models(cfg)["explore"]
    got, ev = [], threading.Event()

    def on(key, payload):
        load_arrays(target, decode(payload).arrays)
        got.append(time.perf_counter())
        ev.set()

    b.subscribe("selfnav/bench/weights/**", on)
    time.sleep(0.5)
    with tempfile.TemporaryDirectory() as out:
        core = LearnerCore(cfg, "bench", out, log=lambda s: None)
        lat, size = [], 0
        for _ in range(n):
            ev.clear()
            t0 = time.perf_counter()
            payload = encode(core.weights("explore"))
            size = len(payload)
            a.put("selfnav/bench/weights/explore", payload)
            if not ev.wait(10):
                raise RuntimeError("weights never arrived")
            lat.append(got[-1] - t0)
    a.close()
    b.close()
    lat.sort()
    return {"bytes": size, "median_ms": round(1000 * lat[len(lat) // 2], 2), "max_ms": round(1000 * lat[-1], 2)}


def stage_sps(rows: list[dict]) -> dict:
    """End-to-end env steps/s of the exploration and navigation stages (collection and PPO together) from a run's
    metrics rows: each stage from the last row before it to its own last row. The rows count the steps the learner
    receives, so the navigation stage's are those of its navigation phase only: its actors also step the
    stages.nav_explore_steps of each episode's exploration phase, which never go on the wire."""
    out = {}
    prev = next(r for r in rows if r["stage"] == "rnet")
    for stage in ("explore", "navigate"):
        mine = [r for r in rows if r["stage"] == stage]
        if mine:
            out[stage] = {"updates": len(mine), "env_steps": mine[-1]["env_steps"] - prev["env_steps"],
                          "steps_per_s": round((mine[-1]["env_steps"] - prev["env_steps"]) /
                                               (mine[-1]["time"] - prev["time"]), 1)}
            prev = mine[-1]
    return out


def train_stage_sps(preset: str, house: str, actors: int, overrides=()) -> dict:
    with tempfile.TemporaryDirectory() as out:
        run = os.path.join(out, "run")
        subprocess.run(selfnav_argv("train", "--preset", preset, "--house", house, *_set_args(overrides), "--out", run,
                                    "--actors", str(actors), "--no-progress"),
                       check=True, capture_output=True, timeout=3600, env=selfnav_env())
        rows = [json.loads(line) for line in open(os.path.join(run, "metrics.jsonl"))]
    return stage_sps(rows)


def _env_and_g_loop(preset: str, house: str, steps: int, with_g: bool, out_q, barrier, overrides=()):
    """One process: an actor's envs stepped at random and, with_g, g run on their views as an actor runs it; nothing
    else."""
    import torch

    torch.set_num_threads(1)
    cfg = bench_config(preset, overrides)
    envs = [make_env(house, cfg, max_steps=10**9) for _ in range(cfg.runtime.envs_per_actor)]
    embed = InferenceG(build_models(cfg)["rnet"].eval(), cfg.runtime.inference_g) if with_g else None
    for i, e in enumerate(envs):
        e.reset(seed=i)
    rng = np.random.default_rng(0)
    barrier.wait()
    t = time.perf_counter()
    with torch.no_grad():
        for _ in range(steps):
            views = [e.step(int(rng.integers(0, 3)))[0] for e in envs]
            if embed is not None:
                embed(torch.from_numpy(np.stack(views)))
    out_q.put(steps * len(envs) / (time.perf_counter() - t))
    for e in envs:
        e.close()


def env_and_g_sps(preset: str, house: str, procs: int = 2, steps: int = 300, with_g: bool = True,
                  overrides=()) -> float:
    """What the env and g alone allow: the summed steps/s of `procs` processes that only step envs and run g (the
    pipeline's floor of work per step), on the same cores as a training run; with_g=False, the env alone (issue
    12's throughput target is a fraction of that)."""
    ctx = mp.get_context("spawn")
    q, barrier = ctx.Queue(), ctx.Barrier(procs)
    ps = [ctx.Process(target=_env_and_g_loop, args=(preset, house, steps, with_g, q, barrier, tuple(overrides)))
          for _ in range(procs)]
    for p in ps:
        p.start()
    got = gather(ps, q, "env_and_g_sps")
    for p in ps:
        p.join()
    return sum(got)


def bench_system(preset: str = "quick", house: str = "0", window: float = 20.0, train: bool = True,
                 overrides=()) -> dict:
    """Every figure of the module docstring on `preset` with `overrides` (SECTION.FIELD=VALUE items, as --set) applied
    alike to the debug loop, the actor processes, the env-alone loops and the training run."""
    import torch

    torch.set_num_threads(1)
    overrides = tuple(overrides)
    cfg = bench_config(preset, overrides)
    cfg.rnet.walk_len, cfg.rnet.n_walks = 1_000_000, 1000
    debug = collect_debug(cfg, house, window)
    one = collect_zenoh(preset, house, 1, window, overrides)
    two = collect_zenoh(preset, house, 2, window, overrides)
    out = {"preset": preset, "house": house, "overrides": list(overrides), "window_s": window,
           "collection_steps_per_s": {"debug": round(debug, 1), "zenoh_1_actor": round(one, 1),
                                      "zenoh_2_actors": round(two, 1)},
           "zenoh_one_actor_over_debug": round(one / debug, 3), "two_actors_over_one": round(two / one, 3),
           "weight_broadcast": broadcast_latency(bench_config(preset, overrides))}
    if train:
        env_only = env_and_g_sps(preset, house, with_g=False, overrides=overrides)
        floor = env_and_g_sps(preset, house, overrides=overrides)
        stages = train_stage_sps(preset, house, 2, overrides)
        out["env_steps_per_s"] = round(env_only, 1)
        out["env_and_g_steps_per_s"] = round(floor, 1)
        out["stages"] = stages
        out["stage_over_env"] = {k: round(v["steps_per_s"] / env_only, 3) for k, v in stages.items()}
        out["stage_over_env_and_g"] = {k: round(v["steps_per_s"] / floor, 3) for k, v in stages.items()}
    return out
