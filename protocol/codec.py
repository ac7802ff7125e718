"""The wire encoding: a small header plus raw array buffers. Never pickle.

Layout (little-endian):

    offset 0   4 bytes   magic b"SNAV"
    offset 4   u16       codec version (1)
    offset 6   u16       schema version (1)
    offset 8   u32       header length N
    offset 12  N bytes   header, UTF-8 JSON: {"type", "meta", "arrays": [{"name", "dtype", "shape", "offset",
                         "nbytes"}]}; offsets are from the start of the data section
    then       padding to a multiple of 8, then the data section: each array's raw C-order bytes, 8-aligned

`decode` validates everything (magic, versions, sizes, dtypes, shapes against the schema, symbol consistency,
finite floats) and raises ProtocolError with the reason; it never trusts a length it has not checked.
"""

from __future__ import annotations

import hashlib
import json
import struct
from dataclasses import dataclass, field

import numpy as np

from selfnav.protocol.schema import COMMANDS, OPEN_DTYPES, REWARD_SOURCES, SCHEMA_VERSION, SCHEMAS, STAGES

MAGIC = b"SNAV"
CODEC_VERSION = 1
_PRE = struct.Struct("<4sHHI")
MAX_MESSAGE_BYTES = 512 * 1024 * 1024
MAX_HEADER_BYTES = 1 << 20


class ProtocolError(ValueError):
    """A message failed validation; str(e) says why."""


@dataclass
class Message:
    type: str
    meta: dict
    arrays: dict[str, np.ndarray] = field(default_factory=dict)


def _pad(n: int) -> int:
    return (-n) % 8


def encode(msg: Message) -> bytes:
    """Validate and encode (a sender learns of a bad message before it leaves)."""
    _validate(msg.type, msg.meta, msg.arrays)
    entries, off = [], 0
    arrs = []
    for name, a in msg.arrays.items():
        a = np.asarray(a, order="C")  # (ascontiguousarray would turn a 0-d array into 1-d)
        entries.append({"name": name, "dtype": str(a.dtype), "shape": list(a.shape), "offset": off,
                        "nbytes": a.nbytes})
        arrs.append(a)
        off += a.nbytes + _pad(a.nbytes)
    header = json.dumps({"type": msg.type, "meta": msg.meta, "arrays": entries}, separators=(",", ":")).encode()
    pre = _PRE.pack(MAGIC, CODEC_VERSION, SCHEMA_VERSION, len(header))
    parts = [pre, header, b"\0" * _pad(len(pre) + len(header))]
    for a in arrs:
        parts += [a.tobytes(), b"\0" * _pad(a.nbytes)]
    return b"".join(parts)


MAX_DIMS = 8
"""No message array has more dimensions (an observation chunk has 4)."""
MAX_META_DEPTH = 16
_DECODE_KINDS = "biuf"  # bool, signed and unsigned integers, floats: every dtype the schema names


def decode(buf: bytes | bytearray | memoryview, max_bytes: int = MAX_MESSAGE_BYTES) -> Message:
    """Decode and validate; raises ProtocolError naming what is wrong (and nothing else, whatever the bytes)."""
    try:
        return _decode(buf, max_bytes)
    except ProtocolError:
        raise
    except (ValueError, TypeError, OverflowError, RecursionError, MemoryError, KeyError, IndexError) as e:
        raise ProtocolError(f"malformed message ({type(e).__name__}: {str(e)[:120]})") from None


def _entry(ent, limit: int) -> tuple[str, np.dtype, tuple[int, ...], int, int]:
    """One header array entry, each field checked for type and range before any arithmetic or allocation."""
    if not isinstance(ent, dict):
        raise ProtocolError(f"bad array entry: {str(ent)[:80]}")
    name, dtype, shape, off, nbytes = (ent.get(k) for k in ("name", "dtype", "shape", "offset", "nbytes"))
    if not isinstance(name, str) or not isinstance(dtype, str):
        raise ProtocolError(f"bad array entry {str(ent)[:80]}: name and dtype must be strings")
    if not isinstance(shape, list) or len(shape) > MAX_DIMS or \
            not all(isinstance(d, int) and not isinstance(d, bool) and 0 <= d <= limit for d in shape):
        raise ProtocolError(f"array {name!r}: shape must be at most {MAX_DIMS} sizes in [0, {limit}], got "
                            f"{str(shape)[:80]}")
    for key, v in (("offset", off), ("nbytes", nbytes)):
        if not isinstance(v, int) or isinstance(v, bool) or not 0 <= v <= limit:
            raise ProtocolError(f"array {name!r}: {key} must be an integer in [0, {limit}], got {str(v)[:40]}")
    try:
        dt = np.dtype(dtype)
    except TypeError:
        raise ProtocolError(f"array {name!r}: unknown dtype {dtype[:40]!r}") from None
    if dt.kind not in _DECODE_KINDS or dt.itemsize == 0 or dt.byteorder == ">":
        raise ProtocolError(f"array {name!r}: dtype {dtype[:40]!r} is not a little-endian bool, int or float")
    count = 1
    for d in shape:  # Python integers: no int64 wrap-around
        count *= d
    if nbytes != count * dt.itemsize:
        raise ProtocolError(f"array {name!r}: {nbytes} bytes but shape {tuple(shape)} of {dt} needs "
                            f"{count * dt.itemsize}")
    return name, dt, tuple(shape), off, nbytes


def _decode(buf, max_bytes: int) -> Message:
    mv = memoryview(buf)
    if len(mv) > max_bytes:
        raise ProtocolError(f"oversized: {len(mv)} bytes > limit {max_bytes}")
    if len(mv) < _PRE.size:
        raise ProtocolError(f"truncated: {len(mv)} bytes, shorter than the {_PRE.size}-byte preamble")
    magic, cver, sver, hlen = _PRE.unpack_from(mv, 0)
    if magic != MAGIC:
        raise ProtocolError(f"bad magic {bytes(magic)!r}")
    if cver != CODEC_VERSION:
        raise ProtocolError(f"codec version {cver}, this build reads {CODEC_VERSION}")
    if sver != SCHEMA_VERSION:
        raise ProtocolError(f"schema version {sver}, this build reads {SCHEMA_VERSION}")
    if hlen > MAX_HEADER_BYTES or _PRE.size + hlen > len(mv):
        raise ProtocolError(f"truncated: header of {hlen} bytes does not fit in {len(mv)} bytes")
    try:
        header = json.loads(bytes(mv[_PRE.size:_PRE.size + hlen]))
    except (UnicodeDecodeError, json.JSONDecodeError) as e:
        raise ProtocolError(f"header is not JSON: {e}") from None
    except (RecursionError, ValueError) as e:  # nested too deep; an integer of thousands of digits
        raise ProtocolError(f"header is not acceptable JSON: {type(e).__name__}: {str(e)[:80]}") from None
    if not isinstance(header, dict) or not isinstance(header.get("arrays"), list):
        raise ProtocolError("header must be an object with an 'arrays' list")
    data0 = _PRE.size + hlen + _pad(_PRE.size + hlen)
    arrays, spans = {}, []
    for ent in header["arrays"]:
        name, dtype, shape, off, nbytes = _entry(ent, len(mv))
        if data0 + off + nbytes > len(mv):
            raise ProtocolError(f"truncated: array {name!r} runs past the end of the message")
        if name in arrays:
            raise ProtocolError(f"array {name!r} appears twice")
        spans.append((off, off + nbytes, name))
        a = np.frombuffer(mv, dtype=dtype, count=nbytes // dtype.itemsize, offset=data0 + off).reshape(shape)
        if dtype.kind == "b" and a.size and a.view(np.uint8).max() > 1:
            raise ProtocolError(f"array {name!r}: bool bytes other than 0 and 1")
        arrays[name] = a
    spans.sort()
    for (_, end, first), (start, _, second) in zip(spans, spans[1:]):
        if start < end:
            raise ProtocolError(f"arrays {first!r} and {second!r} overlap in the data section")
    msg = Message(str(header.get("type")), header.get("meta"), arrays)
    _validate(msg.type, msg.meta, msg.arrays)
    return msg


def _validate(mtype, meta, arrays):
    if mtype not in SCHEMAS:
        raise ProtocolError(f"unknown message type {mtype!r}")
    schema = SCHEMAS[mtype]
    if not isinstance(meta, dict):
        raise ProtocolError(f"{mtype}: meta must be an object")
    for key, typ in schema["meta"].items():
        if key not in meta:
            raise ProtocolError(f"{mtype}: meta field {key!r} missing")
        v = meta[key]
        if (typ is int and (isinstance(v, bool) or not isinstance(v, int))) or not isinstance(v, typ):
            raise ProtocolError(f"{mtype}: meta field {key!r} must be {typ.__name__}, got {type(v).__name__}")
    _check_numbers(mtype, meta)
    _check_meaning(mtype, meta)
    sizes: dict[str, int] = {}
    if schema["open_arrays"]:
        for name, a in arrays.items():
            if str(a.dtype) not in OPEN_DTYPES:
                raise ProtocolError(f"{mtype}: array {name!r} has dtype {a.dtype}, expected one of {OPEN_DTYPES}")
    else:
        unknown = set(arrays) - set(schema["arrays"])
        if unknown:
            raise ProtocolError(f"{mtype}: unknown array(s) {sorted(unknown)}")
        for name, (dtype, shape, required) in schema["arrays"].items():
            if name not in arrays:
                if required:
                    raise ProtocolError(f"{mtype}: array {name!r} missing")
                continue
            a = arrays[name]
            if str(a.dtype) != dtype:
                raise ProtocolError(f"{mtype}: array {name!r} has dtype {a.dtype}, expected {dtype}")
            if len(a.shape) != len(shape):
                raise ProtocolError(f"{mtype}: array {name!r} has shape {a.shape}, expected {shape}")
            for got, want in zip(a.shape, shape):
                if isinstance(want, int):
                    if got != want:
                        raise ProtocolError(f"{mtype}: array {name!r} has shape {a.shape}, expected {shape}")
                elif want is not None:
                    if sizes.setdefault(want, got) != got:
                        raise ProtocolError(f"{mtype}: array {name!r} dimension {want}={got} disagrees with "
                                            f"{want}={sizes[want]} elsewhere")
    for name, a in arrays.items():
        if a.dtype.kind == "f" and a.size and not np.isfinite(a).all():
            raise ProtocolError(f"{mtype}: array {name!r} holds non-finite values")
    if mtype == "weights":
        digest = weights_checksum(arrays)
        if meta["checksum"] != digest:
            raise ProtocolError(f"weights: checksum mismatch ({meta['checksum'][:12]}... != {digest[:12]}...)")


def _check_meaning(mtype, meta):
    """What the schema's types cannot say: counters and versions are not negative, stages and commands are known,
    episode statistics are numbers."""
    for key, typ in SCHEMAS[mtype]["meta"].items():
        if typ is int and meta[key] < 0:
            raise ProtocolError(f"{mtype}: meta field {key!r} must not be negative, got {meta[key]}")
    if "stage" in meta and mtype in ("traj", "control"):
        allowed = STAGES if mtype == "control" else ("explore", "navigate")
        if meta["stage"] not in allowed:
            raise ProtocolError(f"{mtype}: unknown stage {meta['stage'][:40]!r}, expected one of {allowed}")
    if mtype == "control" and meta["command"] not in COMMANDS:
        raise ProtocolError(f"control: unknown command {meta['command'][:40]!r}, expected one of {COMMANDS}")
    if mtype == "traj":
        bad = [k for k, v in meta["episode_stats"].items() if isinstance(v, bool) or not isinstance(v, (int, float))]
        if bad:
            raise ProtocolError(f"traj: episode_stats {sorted(bad)[:5]} must be numbers")
        if meta["sources"] != list(REWARD_SOURCES):
            raise ProtocolError(f"traj: reward sources {str(meta['sources'])[:80]} are not this build's "
                                f"{list(REWARD_SOURCES)}")


def _check_numbers(mtype, obj, path="meta", depth=0):
    if depth > MAX_META_DEPTH:
        raise ProtocolError(f"{mtype}: {path} is nested deeper than {MAX_META_DEPTH} levels")
    if isinstance(obj, float) and obj != obj or isinstance(obj, float) and obj in (float("inf"), float("-inf")):
        raise ProtocolError(f"{mtype}: {path} is not finite")
    if isinstance(obj, dict):
        for k, v in obj.items():
            _check_numbers(mtype, v, f"{path}.{k}", depth + 1)
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            _check_numbers(mtype, v, f"{path}[{i}]", depth + 1)


def weights_checksum(arrays: dict[str, np.ndarray]) -> str:
    """sha256 over names, dtypes, shapes and bytes, in name order."""
    h = hashlib.sha256()
    for name in sorted(arrays):
        a = np.asarray(arrays[name], order="C")
        h.update(f"{name}|{a.dtype}|{a.shape}|".encode())
        h.update(a.tobytes())
    return h.hexdigest()
