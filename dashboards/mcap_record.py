"""MCAP records the wire: one channel per key expression, the protocol's own bytes as messages, the message type's
schema (protocol.schema, as JSON) as the MCAP schema. A recording replays into a learner exactly as the live stream.

    selfnav record --run R --connect EP --out FILE.mcap [--seconds S]    # from a live run
    selfnav replay FILE.mcap --json                                       # validate every message, count by key
"""

from __future__ import annotations

import json
import threading
import time

from mcap.reader import make_reader
from mcap.writer import CompressionType, Writer

from selfnav.protocol.codec import ProtocolError, decode
from selfnav.protocol.schema import SCHEMA_VERSION, SCHEMAS

ENCODING = "selfnav.codec/1"


def _schema_json(mtype: str) -> bytes:
    s = SCHEMAS[mtype]
    return json.dumps({"type": mtype, "schema_version": SCHEMA_VERSION,
                       "meta": {k: v.__name__ for k, v in s["meta"].items()},
                       "arrays": {k: {"dtype": d, "shape": list(sh), "required": r} for k, (d, sh, r) in
                                  s["arrays"].items()}, "open_arrays": s["open_arrays"]}).encode()


class WireRecorder:
    """A transport subscriber that writes every valid message it sees; invalid ones are counted, not written."""

    def __init__(self, path: str):
        self.f = open(path, "wb")
        self.w = Writer(self.f, compression=CompressionType.ZSTD)
        self.w.start(profile="selfnav", library="selfnav")
        self.schemas = {t: self.w.register_schema(f"selfnav.{t}", "jsonschema", _schema_json(t)) for t in SCHEMAS}
        self.channels: dict[str, int] = {}
        self.lock = threading.Lock()
        self.counts: dict[str, int] = {}
        self.invalid = 0

    def __call__(self, key: str, payload: bytes):
        try:
            mtype = decode(payload).type
        except ProtocolError:
            self.invalid += 1
            return
        now = time.time_ns()
        with self.lock:
            ch = self.channels.get(key)
            if ch is None:
                ch = self.w.register_channel(key, ENCODING, self.schemas[mtype])
                self.channels[key] = ch
            self.w.add_message(ch, log_time=now, data=bytes(payload), publish_time=now,
                               sequence=self.counts.get(key, 0))
            self.counts[key] = self.counts.get(key, 0) + 1

    def attach(self, transport, run: str):
        transport.subscribe(f"selfnav/{run}/**", self)

    def close(self):
        with self.lock:
            self.w.finish()
            self.f.close()


def record_live(transport, run: str, path: str, seconds: float | None = None) -> dict:
    """Record run `run`'s wire traffic from `transport` into the MCAP file `path` for `seconds` (None: until
    Ctrl-C), then close both; returns the file and its message counts."""
    rec = WireRecorder(path)
    rec.attach(transport, run)
    t0 = time.monotonic()
    try:
        while seconds is None or time.monotonic() - t0 < seconds:
            time.sleep(0.2)
    except KeyboardInterrupt:
        pass
    transport.close()
    rec.close()
    return {"out": path, "messages": sum(rec.counts.values()), "invalid": rec.invalid}


def read_wire(path: str):
    """Yield (key, log_time_ns, Message) for every message, checking CRCs and re-validating each payload."""
    with open(path, "rb") as f:
        reader = make_reader(f, validate_crcs=True)
        for schema, channel, msg in reader.iter_messages(log_time_order=True):
            if channel.message_encoding != ENCODING:
                raise ValueError(f"{path}: channel {channel.topic} has encoding {channel.message_encoding!r}")
            yield channel.topic, msg.log_time, decode(msg.data)


def summarize(path: str) -> dict:
    counts: dict[str, int] = {}
    types: dict[str, int] = {}
    for key, _, m in read_wire(path):
        counts[key] = counts.get(key, 0) + 1
        types[m.type] = types.get(m.type, 0) + 1
    return {"messages": sum(counts.values()), "by_key": counts, "by_type": types}


def replay_into(path: str, core) -> int:
    """Feed a recording's trajectory and walk messages to a learner core, in recorded order."""
    n = 0
    for _, _, m in read_wire(path):
        if m.type in ("traj", "walk"):
            core.handle(m)
            n += 1
    return n
