"""MCAP records the wire: one channel per key expression, the protocol's own bytes as messages, the message type's
schema (protocol.schema, as JSON) as the MCAP schema. A recording replays into a learner exactly as the live stream.

    selfnav record --run R --connect EP --out FILE.mcap [--seconds S]    # from a live run
    selfnav replay FILE.mcap --json                                       # validate every message, count by key
"""

from __future__ import annotations

import json
import struct
import threading
import time

import numpy as np
import zstandard
from mcap.exceptions import EndOfFile, McapError
from mcap.reader import NonSeekingReader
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


_BROKEN = (McapError, EndOfFile, ValueError, OSError, RuntimeError, struct.error, zstandard.ZstdError)
"""What the MCAP reader raises on a file that breaks off or is corrupt."""


class RecordingError(ValueError):
    """A recording that cannot be read to its end (truncated, corrupt, not selfnav's); names the file."""


def read_wire(path: str, problems: list | None = None):
    """Yield (key, log_time_ns, Message) for every message in file order, checking CRCs and re-validating each
    payload. A file that breaks off (truncated, a bad CRC, a corrupt chunk) raises RecordingError naming the file
    and how many messages came before, after yielding those; with `problems` (a list), the reason is appended there
    instead and the readable part is all that is yielded. Invalid payloads are skipped and reported the same way."""
    n = 0
    try:
        with open(path, "rb") as f:
            reader = NonSeekingReader(f, validate_crcs=True)
            for schema, channel, msg in reader.iter_messages(log_time_order=False):
                if channel.message_encoding != ENCODING:
                    raise RecordingError(f"{path}: channel {channel.topic} has encoding {channel.message_encoding!r}"
                                         f", not {ENCODING!r}: not a selfnav wire recording")
                try:
                    m = decode(msg.data)
                except ProtocolError as e:
                    _problem(problems, f"{path}: message {n} on {channel.topic} is invalid ({e}); skipped")
                    continue
                n += 1
                yield channel.topic, msg.log_time, m
    except RecordingError:
        raise
    except _BROKEN as e:
        why = f"{type(e).__name__}: {e}" if str(e) else type(e).__name__
        _problem(problems, f"{path}: unreadable after {n} messages ({why}); the file is truncated or corrupt")


def _problem(problems: list | None, text: str) -> None:
    if problems is None:
        raise RecordingError(text)
    problems.append(text)


def walks_from_recordings(paths: list[str], problems: list | None = None) -> tuple[list[np.ndarray], dict]:
    """The stage-1 dataset in wire recordings: every complete random walk (all its chunks, in order, through the
    last), as uint8 frames [T, H, W, 3]. Walks cut off by a truncated file or a lost chunk are left out and counted.
    Returns (walks, report)."""
    walks, parts, incomplete = [], {}, 0
    for path in paths:
        for _, _, m in read_wire(path, problems):
            if m.type != "walk":
                continue
            key = (path, m.meta["actor"], m.meta["walk"])
            got = parts.setdefault(key, [])
            if m.meta["chunk"] != len(got):
                incomplete += 1
                parts.pop(key)
                continue
            got.append(np.array(m.arrays["obs"]))
            if m.meta["last"]:
                walks.append(np.concatenate(parts.pop(key)))
    incomplete += len(parts)
    return walks, {"files": len(paths), "walks": len(walks), "frames": int(sum(len(w) for w in walks)),
                   "incomplete_walks": incomplete}


def summarize(path: str, problems: list | None = None) -> dict:
    """Messages by key and by type (of the readable part, with `problems`: see read_wire)."""
    counts: dict[str, int] = {}
    types: dict[str, int] = {}
    for key, _, m in read_wire(path, problems):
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
