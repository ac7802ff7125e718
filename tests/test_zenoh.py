"""Two Zenoh peers on loopback (multicast scouting off): exact counts, large payloads, liveliness join/leave."""

import threading

from selfnav.protocol.transport import ZenohSettings, ZenohTransport
from selfnav.runtime.runs import free_endpoint
from tests.conftest import wait_until


def test_two_peers_exact_counts_and_liveliness():
    ep = free_endpoint()
    a = ZenohTransport(ZenohSettings(listen=[ep]))
    b = ZenohTransport(ZenohSettings(connect=[ep]))
    try:
        got, alive, lock = [], [], threading.Lock()

        def on(k, p):
            with lock:
                got.append(len(p))

        a.subscribe("selfnav/t/traj/**", on)
        a.watch_alive("selfnav/t/alive/**", lambda k, up: alive.append((k, up)))
        b.declare_alive("selfnav/t/alive/actor/a0")
        assert wait_until(lambda: ("selfnav/t/alive/actor/a0", True) in alive, 60)
        payload = b"z" * (3 * 1024 * 1024)
        for _ in range(20):
            b.put("selfnav/t/traj/a0", payload)
        assert wait_until(lambda: len(got) == 20, 120)  # 60 MiB: a deadline, not a speed claim (bench system has those)
        wait_until(lambda: len(got) > 20, 0.2)  # anything extra would come right behind
        assert got == [len(payload)] * 20
    finally:
        b.close()
    assert wait_until(lambda: ("selfnav/t/alive/actor/a0", False) in alive, 60)
    a.close()
