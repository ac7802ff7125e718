"""All the wiring in one place: which worker subscribes to what and publishes where (see protocol.keys.WIRING).

The same two workers run in both runtimes: over Zenoh (one process each) or over the in-process transport (debug
mode, everything in one process). Only the transport differs.
"""

from __future__ import annotations

import queue
import sys
import threading
import time
from collections import deque

from selfnav.protocol import keys
from selfnav.protocol.codec import Message, ProtocolError, decode, encode


class RateLimitedLog:
    """Counts every event and prints at most one line per `period` seconds per kind."""

    def __init__(self, log, period: float = 5.0):
        self.log, self.period = log, period
        self.counts: dict[str, int] = {}
        self._last: dict[str, float] = {}

    def __call__(self, kind: str, text: str):
        self.counts[kind] = self.counts.get(kind, 0) + 1
        now = time.monotonic()
        if now - self._last.get(kind, -1e9) >= self.period:
            self._last[kind] = now
            self.log(f"{text} ({self.counts[kind]} so far)")


def _stderr(text):
    print(text, file=sys.stderr, flush=True)


class _Inbox:
    """Decodes on arrival (the transport's thread); invalid messages are dropped, counted and logged, and so are
    messages that arrive while `max_bytes` of them wait to be drained."""

    def __init__(self, drops: RateLimitedLog, max_bytes: int | None = None):
        self.q: queue.Queue = queue.Queue()
        self.drops = drops
        self.max_bytes, self.bytes = max_bytes, 0
        self._lock = threading.Lock()

    def __call__(self, key: str, payload: bytes):
        n = len(payload)
        with self._lock:
            full = self.max_bytes is not None and self.bytes + n > self.max_bytes
            if not full:
                self.bytes += n
        if full:
            self.drops("inbox_full", f"dropped a message on {key}: {self.bytes} bytes wait to be handled")
            return
        try:
            self.q.put((key, decode(payload), n))
        except ProtocolError as e:
            with self._lock:
                self.bytes -= n
            self.drops("invalid", f"dropped an invalid message on {key}: {e}")

    def drain(self, timeout: float = 0.0):
        out = []
        try:
            out.append(self.q.get(timeout=timeout) if timeout else self.q.get_nowait())
            while True:
                out.append(self.q.get_nowait())
        except queue.Empty:
            pass
        with self._lock:
            self.bytes -= sum(n for _, _, n in out)
        return [(key, msg) for key, msg, _ in out]


class _Sender:
    """Sends from its own thread so a slow link never stalls the simulation; when `capacity` chunks wait, the
    oldest is dropped (counted, logged)."""

    def __init__(self, transport, capacity: int, drops: RateLimitedLog, threaded: bool):
        self.t, self.capacity, self.drops, self.threaded = transport, capacity, drops, threaded
        self.q: deque = deque()
        self.cv = threading.Condition()
        self.dropped = 0
        self._stop = False
        if threaded:
            self.thread = threading.Thread(target=self._loop, daemon=True)
            self.thread.start()

    def send(self, key: str, payload: bytes):
        if not self.threaded:
            self.t.put(key, payload)
            return
        with self.cv:
            if len(self.q) >= self.capacity:
                self.q.popleft()
                self.dropped += 1
                self.drops("send_queue_full", "send queue full: dropped the oldest chunk")
            self.q.append((key, payload))
            self.cv.notify()

    def depth(self) -> int:
        return len(self.q)

    def _loop(self):
        while True:
            with self.cv:
                while not self.q and not self._stop:
                    self.cv.wait(0.5)
                if self._stop and not self.q:
                    return
                key, payload = self.q.popleft()
            try:
                self.t.put(key, payload)
            except Exception as e:  # a closed session at shutdown
                self.drops("send_error", f"send failed: {e}")

    def close(self, timeout: float = 5.0):
        if self.threaded:
            deadline = time.monotonic() + timeout
            while self.q and time.monotonic() < deadline:
                time.sleep(0.01)
            with self.cv:
                self._stop = True
                self.cv.notify()
            self.thread.join(timeout=1.0)


class ActorWorker:
    """Subscribes to weights and control; publishes walk/traj chunks, heartbeats; holds a liveliness token."""

    def __init__(self, transport, core, threaded_send: bool = True, log=_stderr, heartbeat_s: float = 2.0,
                 live=None, clock=time.monotonic, record=None):
        self.t, self.core, self.log, self.live, self.record = transport, core, log, live, record
        self.clock = clock  # the learner timeout's (a test may step it by hand)
        self.drops = RateLimitedLog(log)
        self.inbox = _Inbox(self.drops)
        self.sender = _Sender(transport, core.cfg.runtime.send_queue, self.drops, threaded_send)
        self.heartbeat_s = heartbeat_s
        self._last_beat, self._beat_steps = time.monotonic(), 0
        run, me = core.run, core.id
        self.learner_up: bool | None = None  # None: not seen yet
        self._learner_gone_at = 0.0
        self.learner_lost = False  # gone for longer than runtime.learner_timeout_s
        transport.subscribe(keys.all_of(run, "weights"), self.inbox)
        transport.subscribe(keys.control(run), self.inbox)
        transport.watch_alive(keys.alive(run, "learner", "0"), self._on_learner)
        transport.declare_alive(keys.alive(run, "actor", me))

    def _on_learner(self, key: str, up: bool):
        if self.learner_up is not None and up != self.learner_up:
            self.log(f"actor {self.core.id}: learner {'back' if up else 'gone'}")
        self.learner_up = up
        if not up:
            self._learner_gone_at = self.clock()

    def _check_learner(self) -> bool:
        """Whether a learner is there to receive chunks; flags learner_lost after the timeout."""
        if self.learner_up is not False:
            return True
        timeout = self.core.cfg.runtime.learner_timeout_s
        if timeout > 0 and self.clock() - self._learner_gone_at > timeout and not self.learner_lost:
            self.learner_lost = True
            self.log(f"actor {self.core.id}: no learner for {timeout:g} s, stopping")
        return False

    def tick(self, wait: float = 0.0) -> int:
        """Apply what arrived, run one chunk, send it. Returns the messages sent. Collects nothing while the
        learner is gone."""
        if not self._check_learner():
            time.sleep(wait)  # what arrives stays queued for when the learner is back
            return 0
        for _, msg in self.inbox.drain(0.0 if self.core.ready() else wait):
            try:
                self.core.apply(msg)
            except ValueError as e:
                self.drops("bad_weights", f"ignored weights that do not fit: {e}")
        msgs = self.core.collect()
        for m in msgs:
            key = keys.walk(self.core.run, self.core.id) if m.type == "walk" else keys.traj(self.core.run, self.core.id)
            self.sender.send(key, encode(m))
        if self.live is not None and msgs and self.core.stage != "rnet":
            self.live.actor_map(self.core.map_view(0), self.core.steps_done)
        if self.record is not None and msgs:
            self.record(self.core, msgs)
        self._heartbeat()
        return len(msgs)

    def _heartbeat(self):
        now = time.monotonic()
        if now - self._last_beat < self.heartbeat_s:
            return
        sps = (self.core.steps_done - self._beat_steps) / (now - self._last_beat)
        self._last_beat, self._beat_steps = now, self.core.steps_done
        values = {"steps_per_s": round(sps, 2), "queue_depth": self.sender.depth(), "dropped": self.sender.dropped,
                  "steps": self.core.steps_done, "stage": self.core.stage, "invalid": self.drops.counts.get("invalid", 0)}
        self.sender.send(keys.stats(self.core.run, "actor", self.core.id),
                         encode(Message("stats", {"run": self.core.run, "role": "actor", "id": self.core.id,
                                                  "values": values})))

    def stopped(self) -> bool:
        return self.core.stage == "done" or self.learner_lost

    def run(self, stop: threading.Event | None = None):
        while not self.stopped() and not (stop and stop.is_set()):
            self.tick(wait=0.2)

    def close(self):
        self.sender.close()
        if self.record is not None and hasattr(self.record, "close"):
            self.record.close()


class LearnerWorker:
    """Subscribes to walk/traj chunks, stats and liveliness; publishes weights and control."""

    def __init__(self, transport, core, log=_stderr, control_every_s: float = 1.0, progress=None):
        self.t, self.core, self.log = transport, core, log
        self.drops = RateLimitedLog(log)
        self.inbox = _Inbox(self.drops, max_bytes=core.cfg.runtime.inbox_mb * 2**20)
        self.stats_inbox = _Inbox(self.drops, max_bytes=16 * 2**20)
        self.actors: dict[str, dict] = {}
        self.joined: queue.Queue = queue.Queue()
        self.control_every_s = control_every_s
        self._last_control = 0.0
        self.progress = progress
        self.clock = time.monotonic
        self.alive: set[str] = set()
        self._no_actor_since = self.clock()
        self.gave_up = False  # stopped by runtime.no_actor_timeout_s
        self._welcome_due = False  # joins since the last weights broadcast
        self._last_welcome = -1e9
        self.welcome_every_s = 1.0  # one broadcast for any number of joins within this window
        run = core.run
        transport.subscribe(keys.all_of(run, "walk"), self.inbox)
        transport.subscribe(keys.all_of(run, "traj"), self.inbox)
        transport.subscribe(keys.all_of(run, "stats"), self.stats_inbox)
        transport.watch_alive(keys.all_of(run, "alive"), self._on_alive)
        transport.declare_alive(keys.alive(run, "learner", "0"))

    def _on_alive(self, key: str, joined: bool):
        who = key.rsplit("/alive/", 1)[-1]
        if who.startswith("actor/"):
            self.joined.put((who, joined))

    def publish(self, msgs):
        for m in msgs:
            if m.type == "weights":
                self.t.put(keys.weights(self.core.run, m.meta["model"]), encode(m))
            elif m.type == "control":
                self.t.put(keys.control(self.core.run), encode(m))

    def _membership(self) -> None:
        while not self.joined.empty():
            who, up = self.joined.get()
            self.log(f"{who} {'joined' if up else 'left'}")
            if up:
                self.alive.add(who)
                self._welcome_due = True
            else:
                self.alive.discard(who)
            self.core.actors_alive = len(self.alive)
        now = self.clock()
        if self._welcome_due and now - self._last_welcome >= self.welcome_every_s:
            self._welcome_due, self._last_welcome = False, now  # newcomers need the current weights and stage
            self.publish(self.core.current_weights() + [self.core.control()])
        if self.alive:
            self._no_actor_since = now
        timeout = self.core.cfg.runtime.no_actor_timeout_s
        if timeout > 0 and now - self._no_actor_since > timeout and not self.gave_up:
            self.gave_up = True
            self.log(f"no actor alive for {timeout:g} s: stopping (resume with --resume once actors can run)")

    def poll(self, wait: float = 0.0) -> None:
        self._membership()
        for kind, n in self.drops.counts.items():  # this process's drops, into the metrics rows
            self.core.counters[f"dropped/{kind}"] = n
        for _, msg in self.stats_inbox.drain():
            self.actors[msg.meta["id"]] = msg.meta["values"]
        for key, msg in self.inbox.drain(wait):
            self.core.handle(msg, key)
        out = self.core.step()
        self.publish(out)
        now = time.monotonic()
        if now - self._last_control >= self.control_every_s:
            self._last_control = now
            self.publish([self.core.control()])
        if self.progress is not None:
            self.progress(self)

    def run(self, stop: threading.Event | None = None):
        if stop is not None:  # R's minutes-long training stops for it too
            self.core.should_stop = stop.is_set
        self.publish(self.core.current_weights() + [self.core.control()])
        while self.core.stage != "done" and not (stop and stop.is_set()) and not self.gave_up:
            self.poll(wait=0.05)
        self.publish([self.core.control()])
