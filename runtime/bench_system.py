"""`selfnav bench system`: throughput of the real pipeline, as ratios.

- stage-1 collection: env steps/s received by a learner that only receives, in debug mode and with 1 and 2 actor
  processes over Zenoh on loopback;
- the exploration stage end to end (collection and PPO together), from a `selfnav train` run's metrics;
- weight broadcast latency: encode, publish, receive, decode and load the exploration policy's weights.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import threading
import time

from selfnav.actors.core import ActorCore
from selfnav.agent.config import Config, preset as make_preset
from selfnav.agent.models import build_models, load_arrays
from selfnav.learner.core import LearnerCore
from selfnav.protocol import keys
from selfnav.protocol.codec import decode, encode
from selfnav.protocol.transport import InProcBus, InProcTransport, ZenohSettings, ZenohTransport
from selfnav.runtime.runs import free_endpoint
from selfnav.runtime.workers import ActorWorker, LearnerWorker

WARMUP_S = 6.0


def _walk_cfg_args(preset: str, house: str) -> list[str]:
    return ["--preset", preset, "--house", house, "--set", "rnet.walk_len=1000000", "--set", "rnet.n_walks=1000"]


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


def collect_zenoh(preset: str, house: str, n_actors: int, window: float) -> float:
    ep = free_endpoint()
    t = ZenohTransport(ZenohSettings(listen=[ep]))
    lock, log = threading.Lock(), []

    def on(key, payload):
        n = len(decode(payload).arrays["t"])
        with lock:
            log.append((time.monotonic(), n))

    t.subscribe(keys.all_of("bench", "walk"), on)
    procs = [subprocess.Popen([sys.executable, "-m", "selfnav", "actor", *_walk_cfg_args(preset, house), "--run",
                               "bench", "--id", f"a{i}", "--connect", ep, "--seed", str(i + 1)],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL) for i in range(n_actors)]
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


def explore_stage_sps(preset: str, house: str, actors: int) -> dict:
    with tempfile.TemporaryDirectory() as out:
        run = os.path.join(out, "run")
        subprocess.run([sys.executable, "-m", "selfnav", "train", "--preset", preset, "--house", house, "--out",
                        run, "--actors", str(actors), "--no-progress"], check=True, capture_output=True, timeout=3600)
        rows = [json.loads(line) for line in open(os.path.join(run, "metrics.jsonl"))]
    start = next(r for r in rows if r["stage"] == "rnet")
    exp = [r for r in rows if r["stage"] == "explore"]
    return {"explore_updates": len(exp), "explore_env_steps": exp[-1]["env_steps"] - start["env_steps"],
            "explore_stage_sps": round((exp[-1]["env_steps"] - start["env_steps"]) / (exp[-1]["time"] -
                                                                                     start["time"]), 1)}


def bench_system(preset: str = "quick", house: str = "0", window: float = 20.0, train: bool = True) -> dict:
    import torch

    torch.set_num_threads(1)
    cfg = make_preset(preset)
    cfg.rnet.walk_len, cfg.rnet.n_walks = 1_000_000, 1000
    debug = collect_debug(cfg, house, window)
    one = collect_zenoh(preset, house, 1, window)
    two = collect_zenoh(preset, house, 2, window)
    out = {"preset": preset, "house": house, "window_s": window,
           "collection_steps_per_s": {"debug": round(debug, 1), "zenoh_1_actor": round(one, 1),
                                      "zenoh_2_actors": round(two, 1)},
           "zenoh_one_actor_over_debug": round(one / debug, 3), "two_actors_over_one": round(two / one, 3),
           "weight_broadcast": broadcast_latency(make_preset(preset))}
    if train:
        out["exploration_stage"] = explore_stage_sps(preset, house, 2)
    return out
