"""Well-formed but hostile chunks injected into a debug-mode run: each rejected against the run's config and counted
under its reason; the run still finishes, with finite checkpoints."""

import json
import os

import numpy as np
import torch

from selfnav.agent.config import preset
from selfnav.agent.models import build_models
from selfnav.protocol.codec import _PRE, Message, _pad, encode
from selfnav.protocol.schema import REWARD_SOURCES
from selfnav.runtime.runs import run_debug


def _traj(cfg, D, T=3, chunk=0, last=True, hw=None, actor="a9", **arrays):
    H, W = hw or (cfg.env.height, cfg.env.width)
    a = {"obs": np.zeros((T, H, W, 3), np.uint8), "actions": np.zeros(T, np.int64), "logp": np.full(T, -1.1, np.float32),
         "values": np.zeros(T, np.float32), "rewards": np.zeros((T, len(REWARD_SOURCES)), np.float32),
         "dones": np.zeros(T, bool), "t": np.arange(T), "goal_id": np.zeros(T, np.int64), "pose": np.zeros((T, 4))}
    if last:
        a.update(mem=np.zeros((2, D), np.float32), mem_step=np.arange(2), last_value=np.float32(0.0))
    a.update(arrays)
    meta = {"run": "debug", "actor": actor, "episode": 7, "chunk": chunk, "last": last, "stage": "explore",
            "policy_version": 0, "sources": list(REWARD_SOURCES), "episode_stats": {"coverage_m2": 1.0}}
    return meta, a


def _raw(meta, arrays, edit=None):
    """Encoded without the sender-side checks, so that what only decode can catch reaches the wire."""
    buf = encode(Message("traj", meta, arrays))
    _, c, v, hlen = _PRE.unpack_from(buf, 0)
    data = buf[_PRE.size + hlen + _pad(_PRE.size + hlen):]
    h = json.loads(buf[_PRE.size:_PRE.size + hlen])
    edit(h)
    hb = json.dumps(h).encode()
    pre = _PRE.pack(b"SNAV", c, v, len(hb))
    return pre + hb + b"\0" * _pad(len(pre) + len(hb)) + data


def test_hostile_chunks_are_rejected_by_reason_and_the_run_finishes(tmp_path):
    cfg = preset("tiny")
    D = build_models(cfg)["rnet"].feat_dim
    key = "selfnav/debug/traj/a9"

    def send(t, meta, arrays, k=key):
        t.put(k, encode(Message("traj", meta, arrays)))

    def inject(t):
        m, a = _traj(cfg, D, hw=(16, 16))
        send(t, m, a)  # image_size
        m, a = _traj(cfg, D, mem=np.zeros((2, D + 1), np.float32))
        send(t, m, a)  # feature_width
        for bad in (7, -1):
            m, a = _traj(cfg, D, actions=np.array([0, bad, 1]))
            send(t, m, a)  # action_range (x2)
        m, a = _traj(cfg, D, rewards=np.full((3, len(REWARD_SOURCES)), 3e38, np.float32))
        send(t, m, a)  # out_of_bounds
        m, a = _traj(cfg, D)
        m["policy_version"] = 10**6
        send(t, m, a)  # future_version
        m, a = _traj(cfg, D, actor="a0")
        send(t, m, a)  # sender: a0's name on a9's key
        m, a = _traj(cfg, D, chunk=0, last=False)
        send(t, m, a)  # a first chunk that fits (dropped later: not the stage's), then a second of another height
        m, a = _traj(cfg, D, chunk=1, hw=(cfg.env.height // 2, cfg.env.width))
        send(t, m, a)  # image_size
        # what decode rejects (counted as invalid by the worker)
        m, a = _traj(cfg, D)
        t.put(key, _raw(m, a, lambda h: h["meta"]["episode_stats"].update(coverage_m2="x")))
        t.put(key, _raw(m, a, lambda h: h["meta"].update(chunk=-1)))
        t.put(key, _raw(m, a, lambda h: h["meta"].update(stage="done")))

    core = run_debug(cfg, 1, str(tmp_path), n_actors=1, progress=False, quiet=True, inject=inject)
    assert core.stage == "done"
    rejected = {k.split("/", 1)[1]: v for k, v in core.counters.items() if k.startswith("rejected/")}
    assert rejected == {"image_size": 2, "feature_width": 1, "action_range": 2, "out_of_bounds": 1,
                        "future_version": 1, "sender": 1}
    assert core.dropped.get("invalid") == 3
    log = open(tmp_path / "log.txt").read()
    assert "rejected a traj chunk from 'a9': obs of 16x16" in log
    for name in os.listdir(tmp_path / "checkpoints"):
        ck = torch.load(tmp_path / "checkpoints" / name, weights_only=True)
        for model in ck["models"].values():
            assert all(torch.isfinite(v).all() for v in model.values() if v.is_floating_point()), name


def test_an_update_that_makes_the_weights_non_finite_is_discarded(tmp_path, monkeypatch):
    import selfnav.learner.core as learner_core
    from selfnav.learner.core import LearnerCore

    cfg = preset("tiny")
    cfg.ppo.adv_norm = "running"  # so that the update also moves the advantage moments
    core = LearnerCore(cfg, "r", str(tmp_path), log=lambda s: None)
    core.stage, core.versions["explore"] = "explore", 0
    D = core.models["rnet"].feat_dim
    for i in range(cfg.ppo.episodes_per_batch):
        m, a = _traj(cfg, D, actor="a0")
        m["episode"] = i
        a["dones"][-1] = True
        core.handle(Message("traj", m, {k: np.asarray(v) for k, v in a.items()}), "selfnav/r/traj/a0")
    assert len(core.episodes) == cfg.ppo.episodes_per_batch
    before = {k: v.clone() for k, v in core.models["explore"].state_dict().items()}
    real = learner_core.ppo_update

    def diverging(policy, opt, sched, batch, ppo_cfg, moments=None, reference=None):  # a real update, then a blow-up
        stats = real(policy, opt, sched, batch, ppo_cfg, moments=moments, reference=reference)
        assert moments.count > 0  # the real update saw the batch
        with torch.no_grad():
            next(policy.parameters()).fill_(float("inf"))
        return stats

    monkeypatch.setattr(learner_core, "ppo_update", diverging)
    assert core.step() == []  # nothing published
    assert core.counters["updates_discarded_nonfinite"] == 1 and core.versions["explore"] == 0
    for k, v in core.models["explore"].state_dict().items():
        assert torch.equal(v, before[k]), k  # back to the weights before the update
    assert not core.opt["explore"][0].state  # and the optimiser too (it had not stepped before)
    assert core.adv_moments["explore"].state() == (0.0, 0.0, 0.0)  # and the advantage moments
    with torch.no_grad():
        next(core.models["explore"].parameters()).fill_(float("nan"))
    core.save_checkpoint()
    assert not os.path.exists(tmp_path / "checkpoints" / "latest.pt")  # non-finite weights are never checkpointed


def test_a_navigation_chunk_without_the_views_g_is_rejected_where_the_policy_needs_it(tmp_path):
    """policy.recent_views (or see_g): a navigation chunk that lacks feat is rejected by name, not trained on."""
    from selfnav.learner.core import LearnerCore

    cfg = preset("tiny")
    cfg.policy.recent_views = 2
    core = LearnerCore(cfg, "r", str(tmp_path), log=lambda s: None)
    D = core.models["rnet"].feat_dim
    m, a = _traj(cfg, D, actor="a0")
    m["stage"] = "navigate"
    msg = Message("traj", m, {k: np.asarray(v) for k, v in a.items()})
    kind, detail = core.reject_reason(msg, "selfnav/r/traj/a0")
    assert kind == "missing_feat" and "recent views" in detail
    a["feat"] = np.zeros((3, D), np.float32)
    assert core.reject_reason(Message("traj", m, a), "selfnav/r/traj/a0") is None
    del a["feat"]
    paper = LearnerCore(preset("tiny"), "r", str(tmp_path / "paper"), log=lambda s: None)  # needs no feat
    assert paper.reject_reason(Message("traj", m, a), "selfnav/r/traj/a0") is None


def test_a_navigation_chunk_without_sound_goal_distances_is_rejected_where_the_loss_needs_them(tmp_path):
    """ppo.distance_coef: a navigation chunk without goal_dist, or with a negative one, is rejected by name; -1 (no
    path in the memory graph) is a sound one."""
    from selfnav.learner.core import LearnerCore

    cfg = preset("tiny")
    cfg.ppo.distance_coef = 1.0
    core = LearnerCore(cfg, "r", str(tmp_path), log=lambda s: None)
    m, a = _traj(cfg, core.models["rnet"].feat_dim, actor="a0")
    m["stage"] = "navigate"
    a = {k: np.asarray(v) for k, v in a.items()}
    kind, detail = core.reject_reason(Message("traj", m, a), "selfnav/r/traj/a0")
    assert kind == "missing_goal_dist" and "distance_coef" in detail
    for bad in (-0.5, -2.0):
        a["goal_dist"] = np.array([2.0, bad, -1.0], np.float32)
        kind, detail = core.reject_reason(Message("traj", m, a), "selfnav/r/traj/a0")
        assert kind == "out_of_bounds" and "goal_dist" in detail
    a["goal_dist"] = np.array([2.0, 0.0, -1.0], np.float32)
    assert core.reject_reason(Message("traj", m, a), "selfnav/r/traj/a0") is None
    del a["goal_dist"]
    paper = LearnerCore(preset("tiny"), "r", str(tmp_path / "paper"), log=lambda s: None)  # needs none
    assert paper.reject_reason(Message("traj", m, a), "selfnav/r/traj/a0") is None
