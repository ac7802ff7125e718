"""The runtimes: debug (one process, in-process transport), the learner and actor processes over Zenoh, and the
local launcher behind `selfnav train` that starts them, restarts dead actors and stops everything on Ctrl-C or
SIGTERM."""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import threading
import time

from selfnav.actors.core import ActorCore
from selfnav.agent.config import Config
from selfnav.dashboards.live import LiveView
from selfnav.dashboards.mcap_record import WireRecorder
from selfnav.learner.core import LearnerCore
from selfnav.protocol.transport import InProcBus, InProcTransport, ZenohSettings, ZenohTransport
from selfnav.runtime.workers import ActorWorker, LearnerWorker
from selfnav.storage.atomic import atomic_write_text


def free_endpoint(host: str = "127.0.0.1") -> str:
    with socket.socket() as s:
        s.bind((host, 0))
        return f"tcp/{host}:{s.getsockname()[1]}"


def check_fresh(out: str, resume: bool) -> None:
    """A new run never writes over an old one: without --resume, a folder holding a run is refused."""
    if not resume and any(os.path.exists(os.path.join(out, p)) for p in ("metrics.jsonl", "checkpoints/latest.pt")):
        raise ValueError(f"{out} already holds a run: pass --resume to continue it, or choose another --out")


def prepare_run_folder(out: str, cfg: Config, house, resume: bool) -> None:
    check_fresh(out, resume)
    os.makedirs(out, exist_ok=True)
    cfg_path = os.path.join(out, "config.json")
    if resume and os.path.exists(cfg_path):
        with open(cfg_path) as f:
            saved = Config.from_dict(json.load(f))
        if saved != cfg:
            raise ValueError(f"--resume: the config differs from the one saved in {cfg_path}")
    atomic_write_text(cfg_path, cfg.to_json())
    atomic_write_text(os.path.join(out, "house.json"), json.dumps({"house": house}))


def make_log(out: str, quiet: bool = False):
    path = os.path.join(out, "log.txt")

    def log(text: str):
        line = f"{time.strftime('%H:%M:%S')} {text}"
        with open(path, "a") as f:
            f.write(line + "\n")
        if not quiet:
            print(line, file=sys.stderr, flush=True)

    return log


class Progress:
    """A one-line progress display: stage, updates, env steps, steps/s, latest rewards and coverage."""

    def __init__(self, cfg: Config, enabled: bool = True):
        from tqdm import tqdm

        self.cfg = cfg
        total = 1 + cfg.stages.explore_updates + cfg.stages.navigate_updates
        self.bar = tqdm(total=total, desc="rnet", unit="update", disable=not enabled, dynamic_ncols=True,
                        mininterval=1.0)
        self.seen = 0

    def __call__(self, worker: LearnerWorker):
        core = worker.core
        done = (core.versions["rnet"] >= 0) + core.counters["updates_explore"] + core.counters["updates_navigate"]
        if done > self.seen:
            self.bar.update(done - self.seen)
            self.seen = done
        if getattr(self, "_stage", None) != core.stage:
            self._stage = core.stage
            self.bar.set_description(core.stage)
        post = {"steps": core.counters["env_steps"], "actors": len(worker.actors)}
        if core.history:
            last = core.history[-1]
            for k, short in (("charts/SPS", "sps"), ("episode/coverage_m2", "cov"), ("reward/curiosity", "r_cur"),
                             ("reward/sparse_nav", "r_nav")):
                if last.get(k) is not None:
                    post[short] = round(last[k], 2)
        if post != getattr(self, "_post", None):
            self._post = post
            self.bar.set_postfix(post, refresh=False)

    def close(self):
        self.bar.close()


def _live(target, run, role):
    if not target:
        return None

    return LiveView(target, run, role)


def _learner_core(cfg, out, run, seed, resume, log, init=None):
    """init: (checkpoint path, stage) to start from another run's earlier stages (ignored when resuming)."""

    core = LearnerCore(cfg, run, out, seed=seed, log=log)
    ck = os.path.join(out, "checkpoints", "latest.pt")
    if resume and os.path.exists(ck):
        core.load_checkpoint(ck)
        log(f"resumed from {ck}: stage {core.stage}, versions {core.versions}, env steps "
            f"{core.counters['env_steps']}")
    elif init is not None:
        core.init_from(*init)
    return core


def run_debug(cfg: Config, house, out: str, n_actors: int = 1, seed: int = 0, resume: bool = False,
              run: str = "debug", progress: bool = True, quiet: bool = False, stop_when=None, inject=None,
              init=None, record: str | None = None, rerun: str | None = None):
    """Every component in this process, wired through the in-process transport. stop_when(core) -> bool ends the
    run early (checkpointed, as a Ctrl-C would); inject(transport) may publish extra messages once (tests);
    record: an MCAP file that receives all the wire traffic; rerun: a live Rerun target (dashboards.live)."""

    prepare_run_folder(out, cfg, house, resume)
    log = make_log(out, quiet)
    bus = InProcBus()
    core = _learner_core(cfg, out, run, seed, resume, log, init)
    bar = Progress(cfg, progress)
    live = _live(rerun, run, "a0")
    if live is not None:
        core.on_row = live.metrics
    learner = LearnerWorker(InProcTransport(bus), core, log=log, progress=bar)
    actors = [ActorWorker(InProcTransport(bus), ActorCore(cfg, house, run, f"a{i}", seed=seed + 1 + i),
                          threaded_send=False, log=log, live=live if i == 0 else None) for i in range(n_actors)]
    recorder = None
    if record:
        recorder = WireRecorder(record)
        recorder.attach(InProcTransport(bus), run)
    learner.publish(core.current_weights() + [core.control()])
    if inject is not None:
        inject(InProcTransport(bus))
    try:
        while core.stage != "done":
            if stop_when is not None and stop_when(core):
                core.save_checkpoint()
                log(f"stopped at stage {core.stage}, {core.counters['env_steps']} env steps")
                return core
            for a in actors:
                a.tick()
            learner.poll()
    except KeyboardInterrupt:
        core.save_checkpoint()
        raise
    finally:
        bar.close()
        core.dropped = dict(learner.drops.counts)
        if recorder is not None:
            recorder.close()
        if live is not None:
            live.close()
    for a in actors:
        a.tick()  # they receive the stop
    core.save_checkpoint(tag="final")
    log(f"done: {core.counters['env_steps']} env steps")
    return core


def run_learner(cfg: Config, house, out: str, run: str, listen: str, seed: int = 0, resume: bool = False,
                progress: bool = True, settings: ZenohSettings | None = None, init=None, rerun: str | None = None):
    prepare_run_folder(out, cfg, house, resume)
    log = make_log(out)
    settings = settings or ZenohSettings(listen=[listen])
    transport = ZenohTransport(settings)
    core = _learner_core(cfg, out, run, seed, resume, log, init)
    live = _live(rerun, run, "learner")
    if live is not None:
        core.on_row = live.metrics
    bar = Progress(cfg, progress)
    log(f"learner listening on {settings.listen or settings.connect}, run {run!r}")
    stop = threading.Event()
    signal.signal(signal.SIGTERM, lambda *_: stop.set())
    worker = LearnerWorker(transport, core, log=log, progress=bar)
    try:
        worker.run(stop)
    except KeyboardInterrupt:
        stop.set()
    finally:
        bar.close()
        core.save_checkpoint(tag="final" if core.stage == "done" else None)
        for _ in range(3):  # tell the actors
            worker.publish([core.control()])
            time.sleep(0.05)
        transport.close()
    return core


def run_actor(cfg: Config, house, run: str, actor_id: str, connect: str, seed: int = 0,
              settings: ZenohSettings | None = None, rerun: str | None = None):
    import torch

    torch.set_num_threads(1)
    settings = settings or ZenohSettings(connect=[connect])
    transport = ZenohTransport(settings)
    stop = threading.Event()
    signal.signal(signal.SIGTERM, lambda *_: stop.set())
    worker = ActorWorker(transport, ActorCore(cfg, house, run, actor_id, seed=seed), live=_live(rerun, run, actor_id))
    try:
        worker.run(stop)
    except KeyboardInterrupt:
        pass
    finally:
        worker.close()
        transport.close()


def actor_seed(seed: int, i: int, restarts: int = 0) -> int:
    """The seed of actor i (after `restarts` restarts) in a run seeded `seed`: distinct across actors, restarts and
    run seeds (seed 0 gives 1000 + 17 i + restarts, the seeds of runs made before the run seed reached actors)."""
    return 1000 + 17 * i + restarts + 100_003 * seed


def launch(cfg_args: list[str], out: str, n_actors: int, run: str, endpoint: str | None = None,
           resume: bool = False, max_restarts: int = 10, log=None, progress: bool = True, init=None,
           rerun: str | None = None, seed: int = 0) -> int:
    """Start the learner and n actor processes over Zenoh on this machine; restart actors that die; stop all on
    Ctrl-C or SIGTERM. cfg_args are the shared --preset/--house/... arguments; `seed` seeds the learner and, through
    `actor_seed`, every actor. Returns the learner's exit code."""
    endpoint = endpoint or free_endpoint()
    check_fresh(out, resume)
    os.makedirs(out, exist_ok=True)
    log = log or make_log(out)
    py = [sys.executable, "-m", "selfnav"]
    lcmd = py + ["learner", *cfg_args, "--out", out, "--run", run, "--listen", endpoint, "--seed", str(seed)] \
        + (["--resume"] if resume else []) \
        + ([] if progress else ["--no-progress"]) + (["--init-from", init[0], "--init-stage", init[1]] if init else []) \
        + (["--rerun", rerun] if rerun and not rerun.endswith(".rrd") else [])
    learner = subprocess.Popen(lcmd)
    actors: dict[str, subprocess.Popen] = {}
    restarts = 0

    def start_actor(i: int):
        aid = f"a{i}"
        live = ["--rerun", rerun] if rerun and i == 0 and not rerun.endswith(".rrd") else []
        actors[aid] = subprocess.Popen(py + ["actor", *cfg_args, "--run", run, "--id", aid, "--connect", endpoint,
                                             "--seed", str(actor_seed(seed, i, restarts)), *live],
                                       stdout=subprocess.DEVNULL)

    def terminated(*_):
        raise KeyboardInterrupt  # SIGTERM (docker stop, a scheduler, kill) stops the run as Ctrl-C does

    main_thread = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGTERM, terminated) if main_thread else None
    try:  # from here on a Ctrl-C or SIGTERM stops whatever has started
        for i in range(n_actors):
            start_actor(i)
        log(f"launched learner (pid {learner.pid}) and {n_actors} actors on {endpoint}")
        while learner.poll() is None:
            for aid, proc in list(actors.items()):
                rc = proc.poll()
                if rc is not None and rc != 0 and restarts < max_restarts:
                    restarts += 1
                    log(f"actor {aid} exited with {rc}: restarting ({restarts}/{max_restarts})")
                    start_actor(int(aid[1:]))
            time.sleep(0.5)
    except KeyboardInterrupt:
        log("Ctrl-C or SIGTERM: stopping learner and actors")
        learner.send_signal(signal.SIGTERM)
    finally:
        if main_thread:
            signal.signal(signal.SIGTERM, previous)
        for proc in actors.values():
            if proc.poll() is None:
                proc.send_signal(signal.SIGTERM)
        deadline = time.time() + 20
        for proc in [learner, *actors.values()]:
            try:
                proc.wait(timeout=max(0.1, deadline - time.time()))
            except subprocess.TimeoutExpired:
                proc.kill()
    return learner.returncode
