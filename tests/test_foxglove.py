"""Human-facing MCAP recordings in Foxglove's schemas: what `train --record` and `eval --record` write reads back
through the standard protobuf decoder as what the run produced (the same views, actions and rewards the wire
carried), holds the house, config and versions in its metadata, and passes `rerun mcap check`; Rerun's MCAP
loader converts it to a recording that verifies."""

from __future__ import annotations

import io
import json
import os
import subprocess
import sys

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory
from PIL import Image

from selfnav.agent.config import preset
from selfnav.dashboards.mcap_record import read_wire
from selfnav.protocol.schema import REWARD_SOURCES
from selfnav.runtime.runs import run_debug
from selfnav.sim.env import make_env

RERUN = os.path.join(os.path.dirname(sys.executable), "rerun")
TOPICS = {"/camera", "/pose", "/scene", "/step", "/log"}


def _read(path: str) -> tuple[dict, dict]:
    by_topic: dict[str, list] = {}
    with open(path, "rb") as f:
        reader = make_reader(f, validate_crcs=True, decoder_factories=[DecoderFactory()])
        for schema, channel, msg, proto in reader.iter_decoded_messages(log_time_order=True):
            by_topic.setdefault(channel.topic, []).append((schema.name, msg.log_time, proto))
        meta = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
    return by_topic, meta


def _check(path: str) -> None:
    r = subprocess.run([RERUN, "mcap", "check", path], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stdout + r.stderr


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    out = tmp_path_factory.mktemp("fox")
    run, wire, folder = str(out / "run"), str(out / "wire.mcap"), str(out / "episodes")
    run_debug(preset("tiny"), 1, run, progress=False, quiet=True, record=wire, record_episodes=folder)
    return run, wire, folder


def test_training_episodes_read_back_as_the_run_produced_them(recorded):
    run, wire, folder = recorded
    files = sorted(os.listdir(folder))
    assert files, "no episode recorded"
    chunks: dict[int, list] = {}
    for _, _, m in read_wire(wire):
        if m.type == "traj" and m.meta["actor"] == "a0":
            chunks.setdefault(m.meta["episode"], []).append(m)
    env = make_env(1, preset("tiny"), max_steps=10)
    spec = json.loads(env.unwrapped.spec_house.to_json())
    env.close()
    stages = set()
    for name in files:
        path = os.path.join(folder, name)
        _check(path)
        topics, meta = _read(path)
        assert TOPICS <= set(topics), sorted(topics)
        assert topics["/camera"][0][0] == "foxglove.CompressedImage" and topics["/pose"][0][0] == "foxglove.PoseInFrame"
        assert topics["/scene"][0][0] == "foxglove.SceneUpdate" and topics["/step"][0][0] == "selfnav.Step"
        ep = int(name.split("_")[-1].split(".")[0])
        sent = chunks[ep]
        stages.add(sent[0].meta["stage"])
        obs = np.concatenate([m.arrays["obs"] for m in sent])
        actions = np.concatenate([m.arrays["actions"] for m in sent])
        rewards = np.concatenate([m.arrays["rewards"] for m in sent])
        poses = np.concatenate([m.arrays["pose"] for m in sent])
        cams = [np.asarray(Image.open(io.BytesIO(p.data))) for _, _, p in topics["/camera"]]
        steps = [p for _, _, p in topics["/step"]]
        assert len(cams) == len(steps) == len(obs)
        assert all(np.array_equal(c, o) for c, o in zip(cams, obs))  # lossless PNG: the views the wire carried
        assert [s.action for s in steps] == actions.tolist()
        for k, src in enumerate(REWARD_SOURCES):
            assert np.allclose([getattr(s, f"reward_{src}") for s in steps], rewards[:, k])
        xy = [(p.pose.position.x, p.pose.position.y) for _, _, p in topics["/pose"]]
        assert np.allclose(xy, poses[:, :2])
        assert [t for _, t, _ in topics["/camera"]] == [k * 100_000_000 for k in range(len(obs))]
        assert json.loads(meta["house"]["spec"]) == spec  # the run's house, as a spec anyone can rebuild
        assert json.loads(meta["config"]["config"]) == json.load(open(os.path.join(run, "config.json")))
        assert {"selfnav", "torch", "pybullet", "python"} <= set(meta["versions"])
        # the house is in the first scene update, as boxes in frame "map"
        first = topics["/scene"][0][2].entities[0]
        assert first.id == "house" and first.frame_id == "map" and len(first.cubes) > 10
    assert stages == {"explore", "navigate"}


def test_rerun_loads_a_recorded_episode(recorded, tmp_path):
    _, _, folder = recorded
    path = os.path.join(folder, sorted(os.listdir(folder))[0])
    rrd = str(tmp_path / "ep.rrd")
    r = subprocess.run([RERUN, "mcap", "convert", path, "-o", rrd], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr[-2000:]
    r = subprocess.run([RERUN, "rrd", "verify", rrd], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stdout + r.stderr


def test_eval_record_writes_every_navigation_episode(recorded, tmp_path, cli):
    run, _, _ = recorded
    out = tmp_path / "eval"
    r = cli("eval", run, "--record", out, "--json")
    assert r.returncode == 0, r.stderr[-2000:]
    res = json.loads(r.stdout)
    files = sorted(os.listdir(out))
    assert files == [f"eval_episode_{k:03d}.mcap" for k in range(res["episodes"])]
    goals = set()
    for name in files:
        _check(str(out / name))
        topics, _ = _read(str(out / name))
        assert {"/camera", "/pose", "/step", "/log", "/goal_image"} <= set(topics)
        goals |= {p.goal for _, _, p in topics["/step"] if p.goal >= 0}
        assert any("reached" in p.message or "failed" in p.message for _, _, p in topics["/log"])
    assert goals == set(range(res["n_goals"]))
