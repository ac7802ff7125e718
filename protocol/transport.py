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
import os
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
    gossip_scouting: bool = False
    """Learn of further peers through the ones connected (off: a process talks only to the endpoints it names)."""
    user: str | None = None
    password: str | None = None
    auth_file: str | None = None
    """A credentials file (`user:password` lines, see `read_auth_file`): this process presents its first entry
    and admits only the peers that present one of them (zenoh's usrpwd authentication). None: no authentication."""
    require_peer: bool = True
    """With connect endpoints: fail (ConnectError) unless a peer or router is reached within open_timeout_s."""
    extra_json5: dict = field(default_factory=dict)
    """Further zenoh config entries, key path -> JSON5 value text."""
    open_timeout_s: float = 30.0
    """How long to keep retrying when the endpoint to connect to is not up yet (a router or learner starting)."""


class AuthFileError(ValueError):
    """A credentials or zenoh config file is missing or malformed."""


class ConnectError(ConnectionError):
    """No peer or router was reached at the endpoints to connect to."""


def read_auth_file(path: str) -> list[tuple[str, str]]:
    """The `user:password` entries of a credentials file (one per line; blank lines and # comments skipped)."""
    if not os.path.isfile(path):
        raise AuthFileError(f"credentials file {path!r} does not exist")
    entries = []
    for n, line in enumerate(open(path, encoding="utf-8").read().splitlines(), 1):
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        user, sep, password = line.partition(":")
        if not sep or not user or not password:
            raise AuthFileError(f"{path} line {n}: expected user:password")
        entries.append((user, password))
    if not entries:
        raise AuthFileError(f"credentials file {path!r} holds no user:password line")
    return entries


def read_zenoh_extra(path: str) -> dict:
    """A --zenoh-config file: a JSON object of zenoh config entries, key path -> value; returned as key path ->
    JSON5 text, as ZenohSettings.extra_json5 takes it."""
    try:
        with open(path) as f:
            obj = json.load(f)
    except OSError as e:
        raise AuthFileError(f"zenoh config file {path!r}: {e.strerror}") from None
    except json.JSONDecodeError as e:
        raise AuthFileError(f"zenoh config file {path!r} is not JSON: {e}") from None
    if not isinstance(obj, dict) or not all(isinstance(k, str) for k in obj):
        raise AuthFileError(f"zenoh config file {path!r} must hold an object of key path -> value")
    return {k: json.dumps(v) for k, v in obj.items()}


def write_auth_file(path: str) -> str:
    """A fresh credentials file with one random entry, readable by its owner only; returns path."""
    import secrets

    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
    with os.fdopen(fd, "w") as f:
        f.write(f"selfnav:{secrets.token_urlsafe(24)}\n")
    return path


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
    c.insert_json5("scouting/gossip/enabled", json.dumps(bool(s.gossip_scouting)))
    c.insert_json5("transport/link/rx/max_message_size", str(MAX_MESSAGE_BYTES))
    user, password = s.user, s.password
    if s.auth_file is not None:
        user, password = read_auth_file(s.auth_file)[0]
        c.insert_json5("transport/auth/usrpwd/dictionary_file", json.dumps(os.path.abspath(s.auth_file)))
    if user is not None:
        c.insert_json5("transport/auth/usrpwd/user", json.dumps(user))
        c.insert_json5("transport/auth/usrpwd/password", json.dumps(password or ""))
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
                if "Unable to connect" not in str(e):
                    raise
                if time.monotonic() > deadline:
                    raise ConnectError(self._unreached(settings)) from None
                time.sleep(0.5)
        if settings.connect and settings.mode != "router" and settings.require_peer:
            while not (list(self.session.info.peers_zid()) or list(self.session.info.routers_zid())):
                if time.monotonic() > deadline:
                    self.session.close()
                    raise ConnectError(self._unreached(settings))
                time.sleep(0.05)
        self._pubs: dict[str, object] = {}
        self._keep: list[object] = []
        self._lock = threading.Lock()

    @staticmethod
    def _unreached(s: ZenohSettings) -> str:
        why = "the credentials are wrong" if s.auth_file or s.user else "it requires credentials (--auth FILE)"
        return (f"reached no peer or router at {s.connect} within {s.open_timeout_s:g} s: nothing listens there, or "
                f"{why}")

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
