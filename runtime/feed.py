"""`selfnav bench feed RUN`: how many actors one learner can feed, from a finished run and a measurement.

For each PPO stage of RUN, the learner's capacity is the env steps its updates consume per second of update work
(sum of the batches' valid steps over the sum of `time/update_s`, from metrics.jsonl, measured on the device and
threads that run had); an actor's rate is the env steps/s one actor process collects in that stage with nothing
else to do (measured here, one torch thread, the run's config and house, the run's latest weights). The learner
keeps up with `capacity / rate` actors: more, and their steps wait for an update and age past the policy-lag
limit.
"""

from __future__ import annotations

import json
import os
import time

import numpy as np
import torch

from selfnav.actors.core import ActorCore
from selfnav.agent.config import Config
from selfnav.agent.models import MODEL_NAMES, build_models, to_arrays
from selfnav.protocol.codec import Message

WARMUP_S = 5.0
STAGES = ("explore", "navigate")


def learner_capacity(rows: list[dict]) -> dict:
    """Per PPO stage in `rows` (metrics rows): updates, median update seconds, mean steps per update and the
    capacity sum(batch_steps) / sum(time/update_s) in env steps/s. Rows without the timing (older runs) are skipped."""
    out = {}
    for stage in STAGES:
        mine = [r for r in rows if r.get("stage") == stage and r.get("time/update_s") and "batch_steps" in r]
        if mine:
            secs = [r["time/update_s"] for r in mine]
            steps = [r["batch_steps"] for r in mine]
            out[stage] = {"updates": len(mine), "update_s_median": round(float(np.median(secs)), 3),
                          "steps_per_update": round(float(np.mean(steps)), 1),
                          "learner_steps_per_s": round(sum(steps) / sum(secs), 1)}
    return out


def actor_rate(cfg: Config, house, stage: str, models: dict | None = None, window: float = 20.0,
               seed: int = 0, live=None) -> float:
    """Env steps/s of one ActorCore collecting in `stage` with no learner (weights from `models`, else
    untrained), after a warm-up, on this process's torch threads. live: a dashboards.live.LiveView that gets the
    first env's map after every chunk, as an actor started with --rerun does."""
    actor = ActorCore(cfg, house, "feed", "a0", seed=seed)
    versions = {name: 0 for name in MODEL_NAMES}
    models = models or build_models(cfg)
    for name in MODEL_NAMES:
        src = models[name]
        actor.apply(Message("weights", {"run": "feed", "model": name, "version": 0, "checksum": ""}, to_arrays(src)))
    actor.apply(Message("control", {"run": "feed", "stage": stage, "command": "run", "seq": 1, "versions": versions}))

    def steps(msgs) -> int:
        return sum(len(m.arrays["t"]) for m in msgs if m.type == "traj")

    def collect():
        msgs = actor.collect()
        if live is not None and msgs:
            live.actor_map(actor.map_view(0), actor.steps_done)
        return msgs

    end = time.monotonic() + WARMUP_S
    while time.monotonic() < end:
        collect()
    n, t0 = 0, time.monotonic()
    while time.monotonic() - t0 < window:
        n += steps(collect())
    return n / (time.monotonic() - t0)


def dashboard_cost(preset_name: str = "cpu", house="0", window: float = 20.0, repeats: int = 3) -> dict:
    """One actor's exploration steps/s without and with the live dashboard (streaming to a local web viewer at the
    default rate: the map after every chunk), alternated `repeats` times; the ratio of the medians."""
    from selfnav.agent.config import preset
    from selfnav.dashboards.live import LiveView
    from selfnav.dashboards.serve import start_viewer

    torch.set_num_threads(1)
    cfg = preset(preset_name)
    viewer = start_viewer()
    off, on = [], []
    try:
        live = LiveView(viewer.grpc_url, "bench", "a0")
        for _ in range(repeats):
            off.append(actor_rate(cfg, house, "explore", window=window))
            on.append(actor_rate(cfg, house, "explore", window=window, live=live))
        live.close()
    finally:
        viewer.close()
    return {"preset": preset_name, "house": str(house), "window_s": window, "off_steps_per_s": off,
            "on_steps_per_s": on, "on_over_off": round(float(np.median(on) / np.median(off)), 3)}


def feed_report(run: str, window: float = 20.0) -> dict:
    """The learner capacity of RUN's stages, one actor's rate in each (measured now), and their ratio."""
    torch.set_num_threads(1)
    with open(os.path.join(run, "config.json")) as f:
        cfg = Config.from_dict(json.load(f))
    with open(os.path.join(run, "house.json")) as f:
        house = json.load(f)["house"]
    with open(os.path.join(run, "metrics.jsonl")) as f:
        rows = [json.loads(line) for line in f if line.strip()]
    cap = learner_capacity(rows)
    if not cap:
        raise ValueError(f"{run}/metrics.jsonl has no PPO rows with time/update_s (runs before this benchmark "
                         "existed did not record it)")
    models = build_models(cfg)
    ck = os.path.join(run, "checkpoints", "latest.pt")
    if os.path.exists(ck):
        saved = torch.load(ck, weights_only=True, map_location="cpu")["models"]
        for name, m in models.items():
            m.load_state_dict(saved[name])
    out = {"run": run, "preset": cfg.preset, "stages": {}}
    for stage, c in cap.items():
        rate = actor_rate(cfg, house, stage, models, window)
        out["stages"][stage] = {**c, "actor_steps_per_s": round(rate, 1),
                                "actors_one_learner_feeds": round(c["learner_steps_per_s"] / rate, 1)}
    return out
