import json
import struct

import numpy as np
import pytest

from selfnav.protocol import keys
from selfnav.protocol.codec import Message, ProtocolError, decode, encode, weights_checksum
from selfnav.protocol.schema import REWARD_SOURCES
from selfnav.protocol.transport import InProcBus, InProcTransport, keyexpr_matches


def traj(T=5, J=3, last=True):
    rng = np.random.default_rng(0)
    arrays = {"obs": rng.integers(0, 255, (T, 8, 8, 3), dtype=np.uint8), "actions": np.arange(T) % 3,
              "logp": np.full(T, -1.1, np.float32), "values": np.zeros(T, np.float32),
              "rewards": np.zeros((T, len(REWARD_SOURCES)), np.float32), "dones": np.zeros(T, bool),
              "t": np.arange(T), "goal_id": np.zeros(T, np.int64), "pose": np.zeros((T, 4))}
    if last:
        arrays.update(mem=np.ones((J, 4), np.float32), mem_step=np.arange(J), last_value=np.float32(0.5))
    meta = {"run": "r", "actor": "a0", "episode": 3, "chunk": 0, "last": last, "stage": "explore",
            "policy_version": 2, "sources": list(REWARD_SOURCES), "episode_stats": {"coverage_m2": 4.0}}
    return Message("traj", meta, arrays)


def test_round_trip_every_type():
    m = traj()
    back = decode(encode(m))
    assert back.meta == m.meta and set(back.arrays) == set(m.arrays)
    for k in m.arrays:
        assert np.array_equal(back.arrays[k], m.arrays[k]) and back.arrays[k].dtype == np.asarray(m.arrays[k]).dtype
    assert back.arrays["last_value"].shape == ()
    w = {"a.weight": np.ones((2, 3), np.float32), "bn.num_batches_tracked": np.array(7, np.int64)}
    wm = Message("weights", {"run": "r", "model": "explore", "version": 4, "checksum": weights_checksum(w)}, w)
    back = decode(encode(wm))
    assert back.arrays["bn.num_batches_tracked"].shape == () and back.meta["version"] == 4
    c = Message("control", {"run": "r", "stage": "explore", "command": "run", "seq": 1, "versions": {"rnet": 0}})
    assert decode(encode(c)).meta == c.meta
    s = Message("stats", {"run": "r", "role": "actor", "id": "a0", "values": {"steps_per_s": 3.5}})
    assert decode(encode(s)).meta == s.meta


def _bad(buf, match):
    with pytest.raises(ProtocolError, match=match):
        decode(buf)


def test_rejections_name_the_problem():
    good = encode(traj())
    _bad(good[:10], "truncated")
    _bad(good[:-8], "truncated")
    _bad(b"XXXX" + good[4:], "bad magic")
    _bad(good[:4] + struct.pack("<H", 9) + good[6:], "codec version")
    _bad(good[:6] + struct.pack("<H", 9) + good[8:], "schema version")
    with pytest.raises(ProtocolError, match="oversized"):
        decode(good, max_bytes=100)
    m = traj()
    m.arrays["actions"] = m.arrays["actions"].astype(np.int32)
    with pytest.raises(ProtocolError, match="dtype"):
        encode(m)
    m = traj()
    m.arrays["logp"][1] = np.nan
    with pytest.raises(ProtocolError, match="non-finite"):
        encode(m)
    m = traj()
    m.arrays["values"] = np.zeros(4, np.float32)  # T disagrees
    with pytest.raises(ProtocolError, match="disagrees"):
        encode(m)
    m = traj()
    del m.arrays["obs"]
    with pytest.raises(ProtocolError, match="missing"):
        encode(m)
    m = traj()
    m.meta["episode"] = "three"
    with pytest.raises(ProtocolError, match="episode"):
        encode(m)


def test_nan_smuggled_past_the_encoder_is_caught_on_decode():
    m = traj()
    buf = bytearray(encode(m))
    i = buf.find(np.full(5, -1.1, np.float32).tobytes())
    buf[i:i + 4] = np.float32(np.nan).tobytes()
    _bad(bytes(buf), "non-finite")


def test_weights_checksum_mismatch():
    w = {"a": np.ones(3, np.float32)}
    buf = bytearray(encode(Message("weights", {"run": "r", "model": "m", "version": 1, "checksum": weights_checksum(w)},
                                   w)))
    i = buf.find(np.ones(3, np.float32).tobytes())
    buf[i:i + 4] = np.float32(2.0).tobytes()  # a flipped weight
    _bad(bytes(buf), "checksum")


def test_keys_and_matching():
    assert keys.traj("r1", "a0") == "selfnav/r1/traj/a0"
    with pytest.raises(ValueError, match="actor id"):
        keys.traj("r1", "a/0")
    assert keyexpr_matches("selfnav/r1/traj/**", "selfnav/r1/traj/a0")
    assert keyexpr_matches("selfnav/r1/alive/**", "selfnav/r1/alive/actor/a0")
    assert not keyexpr_matches("selfnav/r1/traj/*", "selfnav/r2/traj/a0")
    assert keyexpr_matches("selfnav/*/control", "selfnav/r1/control")


def test_inproc_transport_and_liveliness():
    bus = InProcBus()
    a, b = InProcTransport(bus), InProcTransport(bus)
    got, alive = [], []
    a.subscribe("selfnav/r/traj/**", lambda k, p: got.append((k, p)))
    b.put("selfnav/r/traj/a0", b"x")
    b.put("selfnav/r/weights/explore", b"y")
    assert got == [("selfnav/r/traj/a0", b"x")]
    b.declare_alive("selfnav/r/alive/actor/a0")
    a.watch_alive("selfnav/r/alive/**", lambda k, up: alive.append((k, up)))
    b.close()
    assert alive == [("selfnav/r/alive/actor/a0", True), ("selfnav/r/alive/actor/a0", False)]


def test_actor_stops_collecting_when_its_learner_leaves_and_exits_after_the_timeout():
    from selfnav.actors.core import ActorCore
    from selfnav.agent.config import preset
    from selfnav.protocol import keys
    from selfnav.runtime.workers import ActorWorker

    cfg = preset("tiny")
    cfg.runtime.learner_timeout_s = 30.0
    bus = InProcBus()
    learner = InProcTransport(bus)
    learner.declare_alive(keys.alive("r", "learner", "0"))
    logs, now = [], [100.0]
    worker = ActorWorker(InProcTransport(bus), ActorCore(cfg, 1, "r", "a0", seed=0), threaded_send=False,
                         log=logs.append, clock=lambda: now[0])
    assert worker.learner_up is True
    assert worker.tick() > 0  # stage rnet needs no weights: a walk chunk goes out
    learner.close()
    assert worker.learner_up is False and worker.tick() == 0 and not worker.stopped()
    now[0] += 29.9  # the clock is the test's: however slow the machine, the timeout is not reached yet
    assert worker.tick() == 0 and not worker.stopped() and not worker.learner_lost
    now[0] += 0.2
    assert worker.tick() == 0 and worker.stopped() and worker.learner_lost
    assert any("learner gone" in m for m in logs) and any("no learner for 30 s" in m for m in logs)
    worker.close()


def test_actor_carries_on_when_its_learner_comes_back():
    from selfnav.actors.core import ActorCore
    from selfnav.agent.config import preset
    from selfnav.protocol import keys
    from selfnav.runtime.workers import ActorWorker

    cfg = preset("tiny")
    bus = InProcBus()
    first = InProcTransport(bus)
    first.declare_alive(keys.alive("r", "learner", "0"))
    worker = ActorWorker(InProcTransport(bus), ActorCore(cfg, 1, "r", "a0", seed=0), threaded_send=False,
                         log=lambda m: None)
    first.close()
    assert worker.tick() == 0
    InProcTransport(bus).declare_alive(keys.alive("r", "learner", "0"))
    assert worker.learner_up is True and worker.tick() > 0 and not worker.stopped()
    worker.close()


def _reheader(buf: bytes, edit) -> bytes:
    """The message with its JSON header changed by edit(header) and the data section kept byte for byte."""
    import json

    from selfnav.protocol.codec import _PRE, _pad
    magic, cver, sver, hlen = _PRE.unpack_from(buf, 0)
    data0 = _PRE.size + hlen + _pad(_PRE.size + hlen)
    header = json.loads(buf[_PRE.size:_PRE.size + hlen])
    edit(header)
    h = json.dumps(header).encode()
    pre = _PRE.pack(magic, cver, sver, len(h))
    return pre + h + b"\0" * _pad(len(pre) + len(h)) + buf[data0:]


def test_reheader_alone_changes_nothing():
    assert np.array_equal(decode(_reheader(encode(traj()), lambda h: None)).arrays["obs"], traj().arrays["obs"])


def test_an_array_whose_byte_count_disagrees_with_its_shape_is_rejected():
    def shrink(h):
        ent = next(e for e in h["arrays"] if e["name"] == "obs")
        ent["nbytes"] = 8  # the shape (5, 8, 8, 3) of uint8 needs 960
    _bad(_reheader(encode(traj()), shrink), "'obs': 8 bytes but shape")


def test_an_array_named_twice_is_rejected():
    def twice(h):  # "t" has the dtype and shape of "actions": the second entry would silently replace the first
        next(e for e in h["arrays"] if e["name"] == "t")["name"] = "actions"
    _bad(_reheader(encode(traj()), twice), "'actions' appears twice")


def _entry_edit(which, **change):
    def edit(h):
        ent = next(e for e in h["arrays"] if e["name"] == which)
        ent.update(change)
    return edit


def test_each_array_entry_check_names_its_own_problem():
    good = encode(traj())
    n = len(good)
    cases = [
        (lambda h: h["arrays"].__setitem__(0, 5), "bad array entry: 5$"),
        (_entry_edit("obs", name=5), "bad array entry .*: name and dtype must be strings"),
        (_entry_edit("obs", dtype=3), "bad array entry .*: name and dtype must be strings"),
        (_entry_edit("obs", shape=5), r"'obs': shape must be at most 8 sizes in \[0, \d+\], got 5$"),
        (_entry_edit("obs", shape=[1] * 9), "'obs': shape must be at most 8 sizes"),
        (_entry_edit("obs", shape=[5, True, 8, 3]), "'obs': shape must be at most 8 sizes"),
        (_entry_edit("obs", shape=[5, -8, 8, 3]), "'obs': shape must be at most 8 sizes"),
        (_entry_edit("obs", shape=[5, 8.0, 8, 3]), "'obs': shape must be at most 8 sizes"),
        (_entry_edit("obs", offset="0"), r"'obs': offset must be an integer in \[0, \d+\], got 0$"),
        (_entry_edit("obs", offset=True), "'obs': offset must be an integer"),
        (_entry_edit("obs", offset=-8), "'obs': offset must be an integer"),
        (_entry_edit("obs", nbytes=10**9), r"'obs': nbytes must be an integer in \[0, \d+\], got 1000000000$"),
        (_entry_edit("obs", dtype="nope"), "'obs': unknown dtype 'nope'"),
        (_entry_edit("obs", dtype=">u1"), None),  # one byte: no byte order, the same dtype as uint8
        (_entry_edit("logp", dtype=">f4"), "'logp': dtype '>f4' is not a little-endian bool, int or float"),
        (_entry_edit("obs", dtype="c8"), "'obs': dtype 'c8' is not a little-endian"),
        (_entry_edit("obs", dtype="O"), "'obs': dtype 'O' is not a little-endian"),
        (_entry_edit("obs", dtype="V1"), "'obs': dtype 'V1' is not a little-endian"),
        (_entry_edit("obs", nbytes=959), r"'obs': 959 bytes but shape \(5, 8, 8, 3\) of uint8 needs 960$"),
        (_entry_edit("obs", offset=n - 100), "truncated: array 'obs' runs past the end of the message"),
        (lambda h: h.__setitem__("arrays", {}), "header must be an object with an 'arrays' list"),
    ]
    for edit, match in cases:
        buf = _reheader(good, edit)
        if match is None:
            assert np.array_equal(decode(buf).arrays["obs"], traj().arrays["obs"])
            continue
        with pytest.raises(ProtocolError, match=match):
            decode(buf)


def test_array_entries_at_the_limits_are_accepted():
    """Eight dimensions, empty dimensions, an empty array ending exactly at the end of the message."""
    w = {"eight": np.ones((1, 1, 1, 1, 1, 1, 1, 2), np.float32), "empty": np.zeros((0, 3), np.float32)}
    msg = Message("weights", {"run": "r", "model": "m", "version": 0, "checksum": weights_checksum(w)}, w)
    back = decode(encode(msg))
    assert back.arrays["eight"].shape == (1,) * 7 + (2,) and back.arrays["empty"].shape == (0, 3)


def _nest(n, leaf=1.0):
    for _ in range(n):
        leaf = {"a": leaf}
    return leaf


def test_each_schema_check_names_its_own_problem():
    nan, inf = float("nan"), float("inf")

    def bad(msg, match):
        with pytest.raises(ProtocolError, match=match):
            encode(msg)

    ctl = {"run": "r", "stage": "explore", "command": "run", "seq": 1, "versions": {"rnet": 0}}
    bad(Message("x", {}), "^unknown message type 'x'$")
    bad(Message("control", [1]), "^control: meta must be an object$")
    bad(Message("control", {k: v for k, v in ctl.items() if k != "seq"}), "^control: meta field 'seq' missing$")
    bad(Message("control", {**ctl, "seq": "1"}), "^control: meta field 'seq' must be int, got str$")
    bad(Message("control", {**ctl, "seq": True}), "^control: meta field 'seq' must be int, got bool$")
    bad(Message("control", {**ctl, "run": 5}), "^control: meta field 'run' must be str, got int$")
    bad(Message("control", {**ctl, "versions": {"rnet": -inf}}), r"^control: meta\.versions\.rnet is not finite$")
    stats = {"run": "r", "role": "actor", "id": "a0"}
    bad(Message("stats", {**stats, "values": {"l": [1.0, nan]}}), r"^stats: meta\.values\.l\[1\] is not finite$")
    bad(Message("stats", {**stats, "values": {"l": [[inf]]}}), r"^stats: meta\.values\.l\[0\]\[0\] is not finite$")
    encode(Message("stats", {**stats, "values": _nest(15)}))  # meta -> values -> 15 levels: 16 deep, the limit
    bad(Message("stats", {**stats, "values": _nest(16)}), r"^stats: meta\.values(\.a){16} is nested deeper than 16 levels$")
    bad(Message("stats", {**stats, "values": {"l": [_nest(15)]}}), r"^stats: meta\.values\.l\[0\](\.a){14} is nested")
    w = {"a": np.ones(2)}
    bad(Message("weights", {"run": "r", "model": "m", "version": 0, "checksum": weights_checksum(w)}, w),
        r"^weights: array 'a' has dtype float64, expected one of \('float32', 'int64'\)$")
    m = traj()
    m.arrays["foo"] = np.zeros(5)
    bad(m, r"^traj: unknown array\(s\) \['foo'\]$")
    m = traj()
    m.arrays["logp"] = np.zeros((5, 1), np.float32)
    bad(m, r"^traj: array 'logp' has shape \(5, 1\), expected \('T',\)$")
    m = traj()
    del m.arrays["goal_id"]  # an optional array absent: the arrays after it are still checked
    m.arrays["pose"] = np.zeros((5, 3))
    bad(m, r"^traj: array 'pose' has shape \(5, 3\), expected \('T', 4\)$")
    m = traj()
    m.arrays["actions"] = m.arrays["actions"].astype(np.int32)
    bad(m, "^traj: array 'actions' has dtype int32, expected int64$")
    m = traj()
    m.arrays["logp"][2] = -inf
    bad(m, "^traj: array 'logp' holds non-finite values$")


def test_what_the_schema_allows_is_accepted():
    encode(Message("control", {"run": "r", "stage": "done", "command": "stop", "seq": 0, "versions": {}}))
    # only traj and control carry a stage: another message may hold any extra field of that name
    encode(Message("stats", {"run": "r", "role": "actor", "id": "a0", "values": {}, "stage": "anything"}))
    m = traj()
    m.meta["stage"] = "navigate"
    m.arrays["dones"][:] = True  # bool bytes of 1
    assert decode(encode(m)).arrays["dones"].all()
    good = encode(traj())
    assert decode(good, max_bytes=len(good)).meta["episode"] == 3  # exactly at the limit


def test_preamble_and_header_limits():
    from selfnav.protocol.codec import _PRE, MAX_HEADER_BYTES

    _bad(_PRE.pack(b"SNAV", 1, 1, 0), "^header is not JSON")  # a 12-byte message: the preamble is whole
    _bad(_PRE.pack(b"SNAV", 1, 1, 50) + b"{" * 8, "^truncated: header of 50 bytes does not fit in 20 bytes$")
    _bad(_PRE.pack(b"SNAV", 1, 1, MAX_HEADER_BYTES + 1) + b" " * (MAX_HEADER_BYTES + 8), "^truncated: header of")
    _bad(_PRE.pack(b"SNAV", 1, 1, 2) + b"[]", "^header must be an object with an 'arrays' list$")
    _bad(_PRE.pack(b"SNAV", 1, 1, 4) + b"\xff\xfe{}", "^header is not JSON")
    header = json.dumps({"type": "control", "meta": {"run": "r", "stage": "explore", "command": "run", "seq": 1,
                                                     "versions": {}}, "arrays": []}).encode()
    header += b" " * (MAX_HEADER_BYTES - len(header))  # a header of exactly the limit
    assert decode(_PRE.pack(b"SNAV", 1, 1, len(header)) + header).meta["seq"] == 1
