"""Bounded memory on the learner side: unfinished episodes, the inbox, liveliness joins; and the no-actor timeout."""

import numpy as np

from selfnav.agent.config import preset
from selfnav.learner.core import LearnerCore
from selfnav.protocol import keys
from selfnav.protocol.codec import Message, decode, encode
from selfnav.protocol.transport import InProcBus, InProcTransport
from selfnav.runtime.workers import LearnerWorker, RateLimitedLog, _Inbox
from tests.test_hostile import _traj


def _rss_bytes() -> int:
    for line in open("/proc/self/status"):
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) * 1024
    raise RuntimeError("no VmRSS")


def _core(tmp_path, **runtime):
    cfg = preset("tiny")
    for k, v in runtime.items():
        setattr(cfg.runtime, k, v)
    core = LearnerCore(cfg, "r", str(tmp_path), log=lambda s: None)
    core.stage, core.versions["rnet"], core.versions["explore"] = "explore", 0, 0
    return cfg, core


def test_two_thousand_unfinished_1mb_chunks_stay_within_the_bound_and_updates_still_land(tmp_path):
    cfg, core = _core(tmp_path, unfinished_mb=64)
    D = core.models["rnet"].feat_dim
    T = 2**20 // (cfg.env.height * cfg.env.width * 3)  # 1 MB of views per chunk
    meta, arrays = _traj(cfg, D, T=T, last=False, actor="a0")
    wire = encode(Message("traj", meta, arrays))
    assert len(wire) > 2**20
    rss0 = _rss_bytes()
    for i in range(2000):  # first chunks of 2000 episodes that never finish, each in its own buffer as off the wire
        msg = decode(bytearray(wire))
        msg.meta["episode"] = i
        core.handle(msg, "selfnav/r/traj/a0")
    grown = _rss_bytes() - rss0
    assert core.unfinished_bytes <= 64 * 2**20 and len(core.partial) <= 64
    assert core.counters["evicted_unfinished"] == 2000 - len(core.partial)
    assert grown < 256 * 2**20, f"RSS grew by {grown / 2**20:.0f} MB"
    for i in range(cfg.ppo.episodes_per_batch):  # whole episodes still make an update
        m, a = _traj(cfg, D, actor="a1")
        m["episode"], a["dones"][-1] = i, True
        core.handle(decode(encode(Message("traj", m, a))), "selfnav/r/traj/a1")
    out = core.step()
    assert core.versions["explore"] == 1 and any(m.type == "weights" for m in out)


def test_the_inbox_drops_what_arrives_past_its_byte_bound_and_recovers_when_drained(tmp_path):
    cfg, core = _core(tmp_path)
    m, a = _traj(cfg, core.models["rnet"].feat_dim, T=60)
    wire = encode(Message("traj", m, a))
    drops = RateLimitedLog(lambda s: None)
    inbox = _Inbox(drops, max_bytes=2 * len(wire) + 10)
    for _ in range(3):
        inbox("selfnav/r/traj/a9", wire)
    assert drops.counts == {"inbox_full": 1} and inbox.bytes == 2 * len(wire)
    assert len(inbox.drain()) == 2 and inbox.bytes == 0
    inbox("selfnav/r/traj/a9", b"junk")  # an invalid message takes no room
    inbox("selfnav/r/traj/a9", wire)
    assert drops.counts == {"inbox_full": 1, "invalid": 1} and inbox.bytes == len(wire)


class Clock:
    def __init__(self):
        self.t = 1000.0

    def __call__(self):
        return self.t


def test_a_thousand_joins_cost_one_weights_broadcast_per_second(tmp_path):
    cfg, core = _core(tmp_path)
    bus = InProcBus()
    worker = LearnerWorker(InProcTransport(bus), core, log=lambda s: None)
    worker.clock = clock = Clock()
    heard = []
    InProcTransport(bus).subscribe(keys.all_of("r", "weights"), lambda k, p: heard.append(k))
    per_broadcast = len(core.current_weights())
    joiners = [InProcTransport(bus) for _ in range(1000)]
    for i, t in enumerate(joiners):
        t.declare_alive(keys.alive("r", "actor", f"a{i}"))
    for _ in range(5):
        worker.poll()
    assert len(worker.alive) == 1000 and len(heard) == per_broadcast  # one broadcast for all of them
    InProcTransport(bus).declare_alive(keys.alive("r", "actor", "late"))
    worker.poll()
    assert len(heard) == per_broadcast  # within the second: it waits ...
    clock.t += 1.0
    worker.poll()
    assert len(heard) == 2 * per_broadcast  # ... and gets the next one


def test_the_learner_stops_after_the_no_actor_timeout(tmp_path):
    cfg, core = _core(tmp_path, no_actor_timeout_s=30.0)
    bus = InProcBus()
    lines = []
    worker = LearnerWorker(InProcTransport(bus), core, log=lines.append)
    worker.clock = clock = Clock()
    worker._no_actor_since = clock.t
    actor = InProcTransport(bus)
    actor.declare_alive(keys.alive("r", "actor", "a0"))
    worker.poll()
    clock.t += 100
    worker.poll()
    assert not worker.gave_up  # an actor is alive: any wait is fine
    actor.close()
    worker.poll()
    clock.t += 29
    worker.poll()
    assert not worker.gave_up
    clock.t += 2
    worker.poll()
    assert worker.gave_up and "no actor alive for 30 s" in lines[-1]
    worker.run()  # returns at once
