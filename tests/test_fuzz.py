"""Codec fuzzing with hypothesis: whatever bytes arrive, `decode` returns a message or raises ProtocolError, and it
allocates no more than the message's own size.

`make test` runs a fixed-seed profile (derandomized: the same examples every run; SELFNAV_FUZZ_EXAMPLES examples
per type and kind, default 1500, 15,000 in all: at 5000 the header fuzz alone took 23-28 s per type on a slow host,
and the suite 904 s, past the 15 minutes it must stay under; at 2500 the fuzz took 105 s of a 908 s suite on a
host at g 282 frames/s, docs/results/suite_time/). A longer, random one:
`SELFNAV_FUZZ_EXAMPLES=100000 SELFNAV_FUZZ_RANDOM=1 pytest tests/test_fuzz.py -s`, which also prints the slowest
decode and the peak memory seen (figures, not assertions: timings are benchmarks here).
"""

import json
import os
import time
import tracemalloc

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from selfnav.protocol.codec import _PRE, Message, ProtocolError, _pad, decode, encode, weights_checksum
from selfnav.protocol.schema import REWARD_SOURCES

EXAMPLES = int(os.environ.get("SELFNAV_FUZZ_EXAMPLES", "1500"))
PROFILE = settings(max_examples=EXAMPLES, derandomize=not os.environ.get("SELFNAV_FUZZ_RANDOM"), deadline=None,
                   database=None, suppress_health_check=list(HealthCheck))


def _messages() -> dict[str, Message]:
    rng = np.random.default_rng(0)
    T, S = 4, len(REWARD_SOURCES)
    traj = Message("traj", {"run": "r", "actor": "a0", "episode": 3, "chunk": 0, "last": True, "stage": "explore",
                            "policy_version": 2, "sources": list(REWARD_SOURCES),
                            "episode_stats": {"coverage_m2": 4.0}},
                   {"obs": rng.integers(0, 255, (T, 8, 8, 3), dtype=np.uint8), "actions": np.arange(T) % 3,
                    "logp": np.full(T, -1.1, np.float32), "values": np.zeros(T, np.float32),
                    "rewards": np.zeros((T, S), np.float32), "dones": np.zeros(T, bool), "t": np.arange(T),
                    "pose": np.zeros((T, 4)), "mem": np.ones((2, 4), np.float32), "mem_step": np.arange(2),
                    "last_value": np.float32(0.5)})
    walk = Message("walk", {"run": "r", "actor": "a0", "walk": 1, "chunk": 2, "last": False},
                   {"obs": rng.integers(0, 255, (T, 8, 8, 3), dtype=np.uint8), "t": np.arange(T),
                    "pose": np.zeros((T, 4))})
    w = {"a.weight": np.ones((2, 3), np.float32), "n": np.array(7, np.int64)}
    weights = Message("weights", {"run": "r", "model": "explore", "version": 4, "checksum": weights_checksum(w)}, w)
    control = Message("control", {"run": "r", "stage": "explore", "command": "run", "seq": 1, "versions": {"rnet": 0}})
    stats = Message("stats", {"run": "r", "role": "actor", "id": "a0", "values": {"steps_per_s": 3.5}})
    return {m.type: m for m in (traj, walk, weights, control, stats)}


MESSAGES = _messages()
ENCODED = {k: encode(m) for k, m in MESSAGES.items()}


def test_the_fixtures_are_valid():
    for k, buf in ENCODED.items():
        assert decode(buf).type == k


def _split(buf: bytes):
    _, _, _, hlen = _PRE.unpack_from(buf, 0)
    data0 = _PRE.size + hlen + _pad(_PRE.size + hlen)
    return json.loads(buf[_PRE.size:_PRE.size + hlen]), buf[data0:]


def _join(header, data: bytes) -> bytes:
    h = json.dumps(header).encode()
    pre = _PRE.pack(b"SNAV", 1, 1, len(h))
    return pre + h + b"\0" * _pad(len(pre) + len(h)) + data


# JSON values a hostile sender might put anywhere in a header
_atoms = st.one_of(st.none(), st.booleans(), st.integers(-2**70, 2**70), st.sampled_from([0, -1, 1, 2**31, 2**63, 2**64]),
                   st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=8),
                   st.sampled_from(["uint8", "int64", "float32", "bool", "V0", ">f4", "O", "U3", "float16", "c8",
                                    "explore", "done", "stop", "obs", "actions", "t"]))
_values = st.recursive(_atoms, lambda c: st.one_of(st.lists(c, max_size=4), st.dictionaries(st.text(max_size=4), c,
                                                                                           max_size=3)), max_leaves=6)


def _paths(obj, prefix=()):
    """Every (path, value) inside a JSON object, containers included."""
    yield prefix, obj
    if isinstance(obj, dict):
        for k, v in obj.items():
            yield from _paths(v, prefix + (k,))
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            yield from _paths(v, prefix + (i,))


def _set(obj, path, value):
    for p in path[:-1]:
        obj = obj[p]
    if isinstance(obj, list) and value is _DELETE:
        obj.pop(path[-1])
    elif value is _DELETE:
        del obj[path[-1]]
    else:
        obj[path[-1]] = value


_DELETE = object()


def _check(buf: bytes, stats: dict):
    """decode(buf) returns or raises ProtocolError; record its time and peak allocation."""
    t = time.perf_counter()
    tracemalloc.start()  # traced only around decode (tracing hypothesis too would cost 10x)
    try:
        decode(buf)
    except ProtocolError:
        pass
    finally:
        peak = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
    stats["slowest_s"] = max(stats["slowest_s"], time.perf_counter() - t)
    assert peak < 2 * len(buf) + 1024 * 1024, f"decode of {len(buf)} bytes allocated {peak}"
    stats["peak"] = max(stats["peak"], peak)


@pytest.fixture(scope="module")
def traced():
    stats = {"slowest_s": 0.0, "peak": 0}
    yield stats
    print(f"\nfuzz: slowest decode {1000 * stats['slowest_s']:.2f} ms, peak allocation {stats['peak']} bytes")


@pytest.mark.parametrize("mtype", sorted(MESSAGES))
def test_header_mutations_are_rejected_cleanly(mtype, traced):
    header, data = _split(ENCODED[mtype])
    paths = [p for p, _ in _paths(header) if p]

    @PROFILE
    @given(st.lists(st.tuples(st.sampled_from(paths), st.one_of(_values, st.just(_DELETE))), min_size=1, max_size=3))
    def run(edits):
        h = json.loads(json.dumps(header))
        for path, value in edits:
            try:
                _set(h, path, value)
            except (KeyError, IndexError, TypeError):
                pass  # the path was removed by an earlier edit
        _check(_join(h, data), traced)

    run()


@pytest.mark.parametrize("mtype", sorted(MESSAGES))
def test_byte_mutations_are_rejected_cleanly(mtype, traced):
    good = ENCODED[mtype]

    @PROFILE
    @given(st.lists(st.tuples(st.integers(0, len(good) - 1), st.integers(0, 255)), min_size=1, max_size=8),
           st.integers(0, len(good)), st.binary(max_size=16))
    def run(flips, cut, tail):
        buf = bytearray(good)
        for i, b in flips:
            buf[i] = b
        _check(bytes(buf[:cut]) + tail if cut < len(good) else bytes(buf), traced)

    run()


def test_hostile_inputs_from_the_review_are_protocol_errors():
    header, data = _split(ENCODED["traj"])
    obs = next(i for i, e in enumerate(header["arrays"]) if e["name"] == "obs")
    cases = {"int64 wrap": {"shape": [2**32, 2**32], "nbytes": 0}, "huge": {"shape": [10**30]},
             "inf bytes": {"nbytes": float("inf")}, "V0": {"dtype": "V0"}, "65 dims": {"shape": [1] * 65},
             "empty but huge": {"shape": [0, 2**40, 2**40, 3], "nbytes": 0}}
    for what, change in cases.items():
        h = json.loads(json.dumps(header))
        h["arrays"][obs].update(change)
        with pytest.raises(ProtocolError):
            decode(_join(h, data))
    nested = b"[" * 100_000 + b"]" * 100_000
    with pytest.raises(ProtocolError, match="not acceptable JSON"):
        decode(_PRE.pack(b"SNAV", 1, 1, len(nested)) + nested)
    digits = b'{"type":"traj","meta":{"episode":' + b"9" * 5000 + b'},"arrays":[]}'
    with pytest.raises(ProtocolError, match="not acceptable JSON"):
        decode(_PRE.pack(b"SNAV", 1, 1, len(digits)) + digits)


def test_meaning_checks():
    def bad(mtype, match, **meta):
        m = MESSAGES[mtype]
        with pytest.raises(ProtocolError, match=match):
            encode(Message(m.type, {**m.meta, **meta}, m.arrays))

    bad("traj", "'episode' must not be negative", episode=-1)
    bad("traj", "'chunk' must not be negative", chunk=-3)
    bad("traj", "unknown stage 'done'", stage="done")
    bad("traj", r"episode_stats \['coverage_m2'\] must be numbers", episode_stats={"coverage_m2": "x"})
    bad("traj", "reward sources", sources=["curiosity"])
    bad("control", "unknown stage 'nap'", stage="nap")
    bad("control", "unknown command 'explode'", command="explode")
    bad("weights", "'version' must not be negative", version=-2)
    header, data = _split(ENCODED["traj"])
    ents = {e["name"]: e for e in header["arrays"]}
    h = json.loads(json.dumps(header))
    next(e for e in h["arrays"] if e["name"] == "t")["offset"] = ents["actions"]["offset"]  # same bytes twice
    with pytest.raises(ProtocolError, match="overlap"):
        decode(_join(h, data))
    buf = bytearray(ENCODED["traj"])
    _, _, _, hlen = _PRE.unpack_from(buf, 0)
    at = _PRE.size + hlen + _pad(_PRE.size + hlen) + ents["dones"]["offset"]
    buf[at] = 2  # a bool byte that is neither 0 nor 1
    with pytest.raises(ProtocolError, match="bool bytes"):
        decode(bytes(buf))
