"""Transports with one interface: Zenoh (peer on loopback by default, or a router topology) and in-process.

    put(key, payload)                      publish bytes (large payloads use congestion control BLOCK)
    subscribe(keyexpr, callback)           callback(key: str, payload: bytes), on a transport thread
    declare_alive(key)                     a liveliness token held until close()
    watch_alive(keyexpr, callback)         callback(key, joined: bool), including tokens that exist already
    close()

Key expressions use Zenoh's syntax (`*` one chunk, `**` any number); the in-process transport matches the same way.
"""

from __future__ import annotations

import json
import re
import threading
import time
from dataclasses import dataclass, field

DEFAULT_ENDPOINT = "tcp/127.0.0.1:7447"
MAX_MESSAGE_BYTES = 512 * 1024 * 1024


@dataclass
class ZenohSettings:
    mode: str = "peer"
    """peer (default), client (to a router) or router."""
    listen: list[str] = field(default_factory=list)
    """Endpoints to listen on. Loopback only unless you say otherwise."""
    connect: list[str] = field(default_factory=list)
    """Endpoints to connect to (the learner's, or a router's)."""
    multicast_scouting: bool = False
    user: str | None = None
    password: str | None = None
    extra_json5: dict = field(default_factory=dict)
    """Further zenoh config entries, key path -> JSON5 value text."""
    open_timeout_s: float = 30.0
    """How long to keep retrying when the endpoint to connect to is not up yet (a router or learner starting)."""


def zenoh_config(s: ZenohSettings):
    """The one place a zenoh.Config is made."""
    import zenoh

    if s.mode not in ("peer", "client", "router"):
        raise ValueError(f"zenoh mode must be peer, client or router, got {s.mode!r}")
    c = zenoh.Config()
    c.insert_json5("mode", json.dumps(s.mode))
    c.insert_json5("listen/endpoints", json.dumps(list(s.listen)))
    c.insert_json5("connect/endpoints", json.dumps(list(s.connect)))
    c.insert_json5("scouting/multicast/enabled", json.dumps(bool(s.multicast_scouting)))
    c.insert_json5("transport/link/rx/max_message_size", str(MAX_MESSAGE_BYTES))
    if s.user is not None:
        c.insert_json5("transport/auth/usrpwd/user", json.dumps(s.user))
        c.insert_json5("transport/auth/usrpwd/password", json.dumps(s.password or ""))
    for k, v in s.extra_json5.items():
        c.insert_json5(k, v)
    return c


class ZenohTransport:
    def __init__(self, settings: ZenohSettings):
        import zenoh

        self._z = zenoh
        deadline = time.monotonic() + settings.open_timeout_s
        while True:
            try:
                self.session = zenoh.open(zenoh_config(settings))
                break
            except zenoh.ZError as e:
                if "Unable to connect" not in str(e) or time.monotonic() > deadline:
                    raise
                time.sleep(0.5)
        self._pubs: dict[str, object] = {}
        self._keep: list[object] = []
        self._lock = threading.Lock()

    def put(self, key: str, payload: bytes):
        with self._lock:
            pub = self._pubs.get(key)
            if pub is None:
                pub = self.session.declare_publisher(key, congestion_control=self._z.CongestionControl.BLOCK)
                self._pubs[key] = pub
        pub.put(payload)

    def subscribe(self, keyexpr: str, callback):
        def handler(sample):
            callback(str(sample.key_expr), sample.payload.to_bytes())

        self._keep.append(self.session.declare_subscriber(keyexpr, handler))

    def declare_alive(self, key: str):
        self._keep.append(self.session.liveliness().declare_token(key))

    def watch_alive(self, keyexpr: str, callback):
        def handler(sample):
            callback(str(sample.key_expr), sample.kind == self._z.SampleKind.PUT)

        self._keep.append(self.session.liveliness().declare_subscriber(keyexpr, history=True, handler=handler))

    def close(self):
        for obj in self._keep:
            try:
                obj.undeclare()
            except Exception:
                pass
        self._keep.clear()
        self.session.close()


def keyexpr_matches(pattern: str, key: str) -> bool:
    """Zenoh key-expression matching for `*` (one chunk) and `**` (zero or more chunks)."""
    rx = "^"
    parts = pattern.split("/")
    for i, part in enumerate(parts):
        sep = "/" if i else ""
        if part == "**":
            rx += "(?:/.*)?" if i else "(?:.*)?"
            continue
        rx += sep + (re.escape(part).replace(r"\*", "[^/]*"))
    return re.match(rx + "$", key) is not None


class InProcBus:
    """The shared medium of in-process transports: delivery is synchronous, in the caller's thread."""

    def __init__(self):
        self.subs: list[tuple[str, object]] = []
        self.alive: dict[str, int] = {}
        self.watchers: list[tuple[str, object]] = []
        self.lock = threading.RLock()


class InProcTransport:
    def __init__(self, bus: InProcBus):
        self.bus = bus
        self._tokens: list[str] = []

    def put(self, key: str, payload: bytes):
        with self.bus.lock:
            subs = list(self.bus.subs)
        for pattern, cb in subs:
            if keyexpr_matches(pattern, key):
                cb(key, bytes(payload))

    def subscribe(self, keyexpr: str, callback):
        with self.bus.lock:
            self.bus.subs.append((keyexpr, callback))

    def declare_alive(self, key: str):
        with self.bus.lock:
            self.bus.alive[key] = self.bus.alive.get(key, 0) + 1
            watchers = list(self.bus.watchers)
        self._tokens.append(key)
        for pattern, cb in watchers:
            if keyexpr_matches(pattern, key):
                cb(key, True)

    def watch_alive(self, keyexpr: str, callback):
        with self.bus.lock:
            self.bus.watchers.append((keyexpr, callback))
            existing = [k for k in self.bus.alive if keyexpr_matches(keyexpr, k)]
        for k in existing:
            callback(k, True)

    def close(self):
        for key in self._tokens:
            with self.bus.lock:
                self.bus.alive[key] -= 1
                gone = self.bus.alive[key] == 0
                if gone:
                    del self.bus.alive[key]
                watchers = list(self.bus.watchers)
            if gone:
                for pattern, cb in watchers:
                    if keyexpr_matches(pattern, key):
                        cb(key, False)
        self._tokens.clear()
