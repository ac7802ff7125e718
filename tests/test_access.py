"""Access control on loopback: zenoh user/password from a credentials file. A stranger without credentials can
neither steer the actors nor feed the learner, in the peer and in the router topology."""

import shutil
import subprocess
import threading

import numpy as np
import pytest

from selfnav.protocol import keys
from selfnav.protocol.codec import Message, decode, encode, weights_checksum
from selfnav.protocol.transport import (AuthFileError, ConnectError, ZenohSettings, ZenohTransport, read_auth_file,
                                        write_auth_file)
from selfnav.runtime.runs import free_endpoint
from tests.conftest import wait_until

RUN = "acc"


def _weights(v):
    w = {"a": np.full(3, float(v), np.float32)}
    return encode(Message("weights", {"run": RUN, "model": "explore", "version": v, "checksum": weights_checksum(w)},
                          w))


def _control():
    return encode(Message("control", {"run": RUN, "stage": "done", "command": "stop", "seq": 9, "versions": {}}))


class Inbox:
    def __init__(self):
        self.got, self.lock = [], threading.Lock()

    def __call__(self, key, payload):
        with self.lock:
            self.got.append((key, decode(payload)))

    def count(self, mtype=None):
        with self.lock:
            return sum(1 for _, m in self.got if mtype is None or m.type == mtype)


def test_credentials_file_round_trip_and_errors(tmp_path):
    path = write_auth_file(str(tmp_path / "a" / "auth.txt"))
    (user, password), = read_auth_file(path)
    assert user == "selfnav" and len(password) >= 24
    assert (tmp_path / "a" / "auth.txt").stat().st_mode & 0o077 == 0  # owner only
    with pytest.raises(AuthFileError, match="does not exist"):
        read_auth_file(str(tmp_path / "nope.txt"))
    (tmp_path / "bad.txt").write_text("# a comment\nuser-without-password\n")
    with pytest.raises(AuthFileError, match="line 2: expected user:password"):
        read_auth_file(str(tmp_path / "bad.txt"))


def _stranger_gets_nothing(listen_side, actor, stranger_settings, learner_in):
    """The stranger sends 20 done controls, 20 forged weights and 20 chunks; the learner sends 20 weights."""
    try:
        stranger = ZenohTransport(stranger_settings)
    except ConnectError:
        stranger = None  # a client without credentials cannot even open: nothing can be sent
    actor_in = Inbox()
    actor.subscribe(keys.all_of(RUN, "weights"), actor_in)
    actor.subscribe(keys.control(RUN), actor_in)
    spy = Inbox()
    try:
        if stranger is not None:
            stranger.subscribe(keys.all_of(RUN, "weights"), spy)
            for i in range(20):
                stranger.put(keys.control(RUN), _control())
                stranger.put(keys.weights(RUN, "explore"), _weights(1000 + i))
                stranger.put(keys.traj(RUN, "a0"), b"SNAV-chunk")
        # the actor's subscription takes a moment to reach the learner: probe until one arrives
        assert wait_until(lambda: listen_side.put(keys.weights(RUN, "explore"), _weights(500)) or
                          actor_in.count("weights") > 0, 30, poll=0.1)
        for i in range(20):
            listen_side.put(keys.weights(RUN, "explore"), _weights(i))
        ours = lambda: sorted(m.meta["version"] for _, m in actor_in.got if m.meta["version"] < 500)  # noqa: E731
        assert wait_until(lambda: len(ours()) >= 20, 30)
        wait_until(lambda: False, 2.0)  # 2 s more for anything late
        assert ours() == list(range(20)) and actor_in.count("control") == 0  # the learner's 20, nothing forged
        assert not [m for _, m in actor_in.got if 1000 <= m.meta["version"]]
        assert learner_in.count() == 0
        assert not [m for _, m in spy.got if m.meta["version"] < 1000]  # the stranger hears its own puts only
    finally:
        if stranger is not None:
            stranger.close()


def test_a_stranger_cannot_steer_or_feed_a_run_in_the_peer_topology(tmp_path):
    auth = write_auth_file(str(tmp_path / "auth.txt"))
    ep = free_endpoint()
    learner = ZenohTransport(ZenohSettings(listen=[ep], auth_file=auth))
    actor = learner_in = None
    try:
        learner_in = Inbox()
        learner.subscribe(keys.all_of(RUN, "traj"), learner_in)
        actor = ZenohTransport(ZenohSettings(connect=[ep], auth_file=auth))
        _stranger_gets_nothing(learner, actor, ZenohSettings(connect=[ep], require_peer=False, open_timeout_s=1),
                               learner_in)
    finally:
        if actor is not None:
            actor.close()
        learner.close()


def test_a_stranger_cannot_steer_or_feed_a_run_in_the_router_topology(tmp_path):
    auth = write_auth_file(str(tmp_path / "auth.txt"))
    ep = free_endpoint()
    router = ZenohTransport(ZenohSettings(mode="router", listen=[ep], auth_file=auth))
    opened = []
    try:
        learner = ZenohTransport(ZenohSettings(mode="client", connect=[ep], auth_file=auth))
        opened.append(learner)
        learner_in = Inbox()
        learner.subscribe(keys.all_of(RUN, "traj"), learner_in)
        actor = ZenohTransport(ZenohSettings(mode="client", connect=[ep], auth_file=auth))
        opened.append(actor)
        _stranger_gets_nothing(learner, actor, ZenohSettings(mode="client", connect=[ep], require_peer=False,
                                                             open_timeout_s=1), learner_in)
    finally:
        for t in opened:
            t.close()
        router.close()


def test_wrong_or_missing_credentials_are_named(tmp_path, cli):
    auth = write_auth_file(str(tmp_path / "auth.txt"))
    other = write_auth_file(str(tmp_path / "other.txt"))
    ep = free_endpoint()
    learner = ZenohTransport(ZenohSettings(listen=[ep], auth_file=auth))
    try:
        with pytest.raises(ConnectError, match="credentials are wrong"):
            ZenohTransport(ZenohSettings(connect=[ep], auth_file=other, open_timeout_s=1))
        with pytest.raises(ConnectError, match=r"requires credentials \(--auth FILE\)"):
            ZenohTransport(ZenohSettings(connect=[ep], open_timeout_s=1))
    finally:
        learner.close()
    r = cli("actor", "--preset", "tiny", "--connect", ep, "--auth", tmp_path / "missing.txt")
    assert r.returncode == 2 and "missing.txt' does not exist" in r.stderr


@pytest.mark.skipif(shutil.which("openssl") is None, reason="openssl is needed to make test certificates")
def test_tls_from_a_zenoh_config_file(tmp_path):
    """TLS through --zenoh-config files: a listener with a certificate signed by a test CA, a client that trusts the
    CA receives what is sent; a client without the CA reaches no one."""
    import json as _json

    from selfnav.protocol.transport import read_zenoh_extra

    d = str(tmp_path)

    def ssl(*args):
        subprocess.run(["openssl", *args], cwd=d, check=True, capture_output=True, timeout=60)

    ssl("req", "-x509", "-newkey", "rsa:2048", "-nodes", "-keyout", "ca.key", "-out", "ca.pem", "-days", "1",
        "-subj", "/CN=selfnav-test-ca")
    ssl("req", "-newkey", "rsa:2048", "-nodes", "-keyout", "server.key", "-out", "server.csr", "-subj", "/CN=localhost")
    (tmp_path / "ext.cnf").write_text("subjectAltName=DNS:localhost,IP:127.0.0.1\n")
    ssl("x509", "-req", "-in", "server.csr", "-CA", "ca.pem", "-CAkey", "ca.key", "-CAcreateserial", "-out",
        "server.pem", "-days", "1", "-extfile", "ext.cnf")
    (tmp_path / "listen.json").write_text(_json.dumps({"transport/link/tls/listen_certificate": f"{d}/server.pem",
                                                       "transport/link/tls/listen_private_key": f"{d}/server.key"}))
    (tmp_path / "connect.json").write_text(_json.dumps({"transport/link/tls/root_ca_certificate": f"{d}/ca.pem"}))
    port = free_endpoint().rsplit(":", 1)[1]
    ep = f"tls/localhost:{port}"
    listener = ZenohTransport(ZenohSettings(listen=[ep], extra_json5=read_zenoh_extra(str(tmp_path / "listen.json"))))
    try:
        got = Inbox()
        listener.subscribe(keys.all_of(RUN, "weights"), got)
        client = ZenohTransport(ZenohSettings(connect=[ep], open_timeout_s=10,
                                              extra_json5=read_zenoh_extra(str(tmp_path / "connect.json"))))
        try:
            assert wait_until(lambda: client.put(keys.weights(RUN, "explore"), _weights(0)) or got.count() > 0, 30,
                              poll=0.1)  # the first that arrives: the TLS link is up and the subscription known
        finally:
            client.close()
        with pytest.raises(ConnectError):
            ZenohTransport(ZenohSettings(connect=[ep], open_timeout_s=1))
    finally:
        listener.close()
