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

from selfnav.protocol.schema import OPEN_DTYPES, SCHEMA_VERSION, SCHEMAS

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


def decode(buf: bytes | bytearray | memoryview, max_bytes: int = MAX_MESSAGE_BYTES) -> Message:
    """Decode and validate; raises ProtocolError naming what is wrong."""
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
    if not isinstance(header, dict) or not isinstance(header.get("arrays"), list):
        raise ProtocolError("header must be an object with an 'arrays' list")
    data0 = _PRE.size + hlen + _pad(_PRE.size + hlen)
    arrays = {}
    for ent in header["arrays"]:
        try:
            name, dtype, shape = str(ent["name"]), np.dtype(ent["dtype"]), tuple(int(s) for s in ent["shape"])
            off, nbytes = int(ent["offset"]), int(ent["nbytes"])
        except (KeyError, TypeError, ValueError) as e:
            raise ProtocolError(f"bad array entry {ent!r}: {e}") from None
        if dtype.hasobject or any(s < 0 for s in shape):
            raise ProtocolError(f"array {name!r}: invalid dtype or shape")
        expect = int(np.prod(shape, dtype=np.int64)) * dtype.itemsize
        if nbytes != expect:
            raise ProtocolError(f"array {name!r}: {nbytes} bytes but shape {shape} of {dtype} needs {expect}")
        if off < 0 or data0 + off + nbytes > len(mv):
            raise ProtocolError(f"truncated: array {name!r} runs past the end of the message")
        if name in arrays:
            raise ProtocolError(f"array {name!r} appears twice")
        arrays[name] = np.frombuffer(mv, dtype=dtype, count=int(np.prod(shape, dtype=np.int64)),
                                     offset=data0 + off).reshape(shape)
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


def _check_numbers(mtype, obj, path="meta"):
    if isinstance(obj, float) and obj != obj or isinstance(obj, float) and obj in (float("inf"), float("-inf")):
        raise ProtocolError(f"{mtype}: {path} is not finite")
    if isinstance(obj, dict):
        for k, v in obj.items():
            _check_numbers(mtype, v, f"{path}.{k}")
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            _check_numbers(mtype, v, f"{path}[{i}]")


def weights_checksum(arrays: dict[str, np.ndarray]) -> str:
    """sha256 over names, dtypes, shapes and bytes, in name order."""
    h = hashlib.sha256()
    for name in sorted(arrays):
        a = np.asarray(arrays[name], order="C")
        h.update(f"{name}|{a.dtype}|{a.shape}|".encode())
        h.update(a.tobytes())
    return h.hexdigest()
