"""The compose topology run as containers (deploy/docker-compose.yml with podman-compose and the image `make image`
builds): a router, a learner, 2 actors and the dashboard on the tiny preset. The learner and an actor are killed
with SIGKILL mid-run; compose restarts both, the learner resumes from its checkpoint on the host volume, the run
finishes, and `down` leaves nothing running. Minutes long: `make compose-test` runs it (SELFNAV_COMPOSE_TEST=1);
`make test` skips it."""

from __future__ import annotations

import json
import os
import shutil
import signal
import socket
import subprocess
import time
import urllib.request

import pytest
import torch

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
COMPOSE_FILE = os.path.join(ROOT, "deploy", "docker-compose.yml")
ENGINE = os.environ.get("ENGINE", "podman")
COMPOSE = os.environ.get("COMPOSE", f"{ENGINE}-compose")
PROJECT = "selfnav-compose-test"

pytestmark = pytest.mark.skipif(
    os.environ.get("SELFNAV_COMPOSE_TEST") != "1",
    reason="runs containers for minutes: `make compose-test` (podman, podman-compose and `make image`)")


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _sh(*cmd, env=None, check=True, timeout=600) -> str:
    r = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=timeout)
    if check and r.returncode != 0:
        raise AssertionError(f"{' '.join(cmd)} exited {r.returncode}:\n{r.stdout[-2000:]}\n{r.stderr[-2000:]}")
    return r.stdout


def _state(name: str) -> dict:
    out = _sh(ENGINE, "inspect", name, "--format", "{{json .State}}|{{.RestartCount}}")
    state, restarts = out.strip().rsplit("|", 1)
    return {**json.loads(state), "restarts": int(restarts)}


def _wait(what: str, cond, deadline_s: float, every: float = 1.0):
    end = time.time() + deadline_s
    while time.time() < end:
        value = cond()
        if value:
            return value
        time.sleep(every)
    raise AssertionError(f"timed out after {deadline_s:.0f} s waiting for {what}")


def _rows(run_dir: str) -> list[dict]:
    path = os.path.join(run_dir, "metrics.jsonl")
    if not os.path.exists(path):
        return []
    with open(path) as f:
        return [json.loads(line) for line in f if line.strip()]


def _ours(*names) -> list[str]:
    out = _sh(ENGINE, "ps", "-a", "--filter", f"label=io.podman.compose.project={PROJECT}", "--format", "{{.Names}}")
    return [n for n in out.split() if not names or any(n.endswith(x) for x in names)]


def test_compose_topology_runs_as_containers_and_survives_sigkill(tmp_path):
    for tool in (ENGINE, COMPOSE):
        assert shutil.which(tool), f"{tool} is not installed (make compose-test needs podman and podman-compose)"
    image = os.environ.get("IMAGE", "selfnav:latest")
    assert subprocess.run([ENGINE, "image", "exists", image]).returncode == 0, f"no image {image}: run `make image`"
    runs, auth = tmp_path / "runs", tmp_path / "auth.txt"
    runs.mkdir()
    _sh("selfnav" if shutil.which("selfnav") else os.path.join(ROOT, ".venv", "bin", "selfnav"), "auth", "new",
        str(auth))
    ports = {k: str(_free_port()) for k in ("ROUTER_PORT", "DASHBOARD_PORT", "DASHBOARD_GRPC_PORT")}
    env = {**os.environ, "SELFNAV_IMAGE": image, "PRESET": "tiny", "HOUSE": "1", "RUN": "ctest", "ACTORS": "2",
           "RUNS_DIR": str(runs), "AUTH_FILE": str(auth), **ports,
           # long enough to kill things mid-run; a checkpoint at every explore update
           "SET": "stages.explore_updates=16 stages.navigate_updates=4 runtime.checkpoint_every=1"}
    compose = [COMPOSE, "-p", PROJECT, "-f", COMPOSE_FILE]
    run_dir = str(runs / "ctest")
    _sh(*compose, "down", env=env, check=False)
    try:
        _sh(*compose, "up", "-d", env=env)
        learner, actor = f"{PROJECT}_learner_1", f"{PROJECT}_actor_1"
        assert sorted(_ours("_actor_1", "_actor_2")) == [actor, f"{PROJECT}_actor_2"]
        # the dashboard serves its web viewer on 127.0.0.1
        _wait("the dashboard's web viewer", lambda: _http_ok(f"http://127.0.0.1:{ports['DASHBOARD_PORT']}/"), 120)

        # 1. the learner, killed after its second exploration checkpoint, is restarted and resumes from it
        _wait("two exploration updates", lambda: sum(r.get("stage") == "explore" for r in _rows(run_dir)) >= 2, 600)
        os.kill(_state(learner)["Pid"], signal.SIGKILL)
        _wait("the learner's restart", lambda: _state(learner)["restarts"] >= 1 and _state(learner)["Running"], 120)
        _wait("the learner resuming", lambda: "resumed from /runs/ctest/checkpoints/latest.pt" in
              open(os.path.join(run_dir, "log.txt")).read(), 120)

        # 2. an actor killed mid-run is restarted by compose and the run goes on
        _wait("the learner's next update", lambda: any(r.get("stage") in ("explore", "navigate")
                                                       for r in _rows(run_dir)[-1:]), 300)
        os.kill(_state(actor)["Pid"], signal.SIGKILL)
        _wait("the actor's restart", lambda: _state(actor)["restarts"] >= 1, 120)

        # 3. the run finishes: exit code 0, its checkpoints on the host volume
        _wait("the learner to finish", lambda: not _state(learner)["Running"] and _state(learner)["restarts"] >= 1
              and os.path.exists(os.path.join(run_dir, "checkpoints", "final.pt")), 900, every=2)
        assert _state(learner)["ExitCode"] == 0
        ck = torch.load(os.path.join(run_dir, "checkpoints", "final.pt"), weights_only=True, map_location="cpu")
        assert ck["stage"] == "done" and ck["counters"]["updates_explore"] == 16
        assert ck["counters"]["updates_navigate"] == 4
        rows = _rows(run_dir)
        for stage in ("explore", "navigate"):  # the rows redone after the kill replaced, none twice
            ups = [r["update"] for r in rows if r.get("stage") == stage]
            assert ups == sorted(set(ups)) and ups[-1] == (16 if stage == "explore" else 4), (stage, ups)
        log = open(os.path.join(run_dir, "log.txt")).read()
        assert log.count(" joined") >= 3, log  # both actors, and the restarted one again
    finally:
        logs = {n: _sh(ENGINE, "logs", "--tail", "30", n, check=False) for n in _ours()}
        _sh(*compose, "down", env=env, check=False)
    left = _ours()
    assert left == [], f"compose down left containers: {left}\n{logs}"


def _http_ok(url: str) -> bool:
    try:
        with urllib.request.urlopen(url, timeout=5) as r:
            return r.status == 200
    except OSError:
        return False
