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

import torch

from selfnav.actors.core import ActorCore
from selfnav.agent.config import Config
from selfnav.storage.progress import progress_bar
from selfnav.dashboards.mcap_record import WireRecorder
from selfnav.learner.core import NAV_INIT_CHECKPOINT_NEEDS, LearnerCore
from selfnav.protocol.transport import (InProcBus, InProcTransport, ZenohSettings, ZenohTransport, read_auth_file,
                                        write_auth_file)
from selfnav.runtime.child import selfnav_argv, selfnav_env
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
        self.cfg = cfg
        total = 1 + cfg.stages.explore_updates + cfg.stages.navigate_updates
        self.bar = progress_bar(total=total, desc="rnet", unit="update", disable=not enabled, dynamic_ncols=True,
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
    from selfnav.dashboards.live import LiveView  # here: a run without a dashboard never loads rerun (~1 s a process)

    return LiveView(target, run, role)


def _episode_recorder(folder: str | None, cfg: Config):
    if not folder:
        return None
    from selfnav.dashboards.foxglove_record import ActorRecorder

    return ActorRecorder(folder, cfg.to_dict())


def _with_events(core, log, live):
    """The learner's metrics rows, log lines (actors joining and leaving, stage changes, rejected messages) and
    checkpoints go to the live view too; returns the log to use from here on."""
    def both(line: str):
        log(line)
        live.event(line)

    core.on_row, core.on_event, core.log = live.metrics, live.event, both
    return both


def _learner_core(cfg, out, run, seed, resume, log, init=None, device="cpu"):
    """init: (checkpoint path, stage) to start from another run's earlier stages (ignored when resuming)."""

    core = LearnerCore(cfg, run, out, seed=seed, log=log, device=device)
    if core.device.type != "cpu":
        log(f"learner on {core.device}")
    ck = os.path.join(out, "checkpoints", "latest.pt")
    if resume and os.path.exists(ck):
        core.load_checkpoint(ck)
        log(f"resumed from {ck}: stage {core.stage}, versions {core.versions}, env steps "
            f"{core.counters['env_steps']}")
    elif init is not None:
        core.init_from(*init)
    if cfg.stages.nav_init == "checkpoint" and core.stage in ("rnet", "explore"):  # fail now, not after two stages
        raise ValueError(NAV_INIT_CHECKPOINT_NEEDS)
    return core


def run_debug(cfg: Config, house, out: str, n_actors: int = 1, seed: int = 0, resume: bool = False,
              run: str = "debug", progress: bool = True, quiet: bool = False, stop_when=None, inject=None,
              init=None, record: str | None = None, rerun: str | None = None, device="cpu", actor_device="cpu",
              record_episodes: str | None = None):
    """Every component in this process, wired through the in-process transport. stop_when(core) -> bool ends the
    run early (checkpointed, as a Ctrl-C would); inject(transport) may publish extra messages once (tests);
    record: an MCAP file that receives all the wire traffic; rerun: a live Rerun target (dashboards.live);
    device, actor_device: where the learner trains and the actors infer (torch devices); record_episodes: a folder
    where the first actor writes every 10th episode as a Foxglove MCAP file (dashboards.foxglove_record)."""

    prepare_run_folder(out, cfg, house, resume)
    log = make_log(out, quiet)
    bus = InProcBus()
    core = _learner_core(cfg, out, run, seed, resume, log, init, device)
    bar = Progress(cfg, progress)
    live = _live(rerun, run, "a0")
    if live is not None:
        log = _with_events(core, log, live)
    learner = LearnerWorker(InProcTransport(bus), core, log=log, progress=bar)
    actors = [ActorWorker(InProcTransport(bus), ActorCore(cfg, house, run, f"a{i}", seed=seed + 1 + i,
                                                                device=actor_device),
                          threaded_send=False, log=log, live=live if i == 0 else None,
                          record=_episode_recorder(record_episodes, cfg) if i == 0 else None)
              for i in range(n_actors)]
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
        a.close()  # (finishes its episode recordings)
    core.save_checkpoint(tag="final")
    log(f"done: {core.counters['env_steps']} env steps")
    return core


def run_learner(cfg: Config, house, out: str, run: str, listen: str, seed: int = 0, resume: bool = False,
                progress: bool = True, settings: ZenohSettings | None = None, init=None, rerun: str | None = None,
                device="cpu", ppo_threads: int | None = None):
    """The learner process. ppo_threads: torch threads while the PPO stages run (None: as set for R), for a learner
    that shares its cores with actors then (R trains while the actors wait)."""
    prepare_run_folder(out, cfg, house, resume)
    log = make_log(out)
    settings = settings or ZenohSettings(listen=[listen])
    try:
        transport = ZenohTransport(settings)
    except Exception as e:  # zenoh.ZError
        if "Address already in use" in str(e):
            raise AddressInUse(f"cannot listen on {settings.listen}: the address is in use") from None
        raise
    core = _learner_core(cfg, out, run, seed, resume, log, init, device)
    if ppo_threads is not None:
        core.on_stage = stage_threads(torch.get_num_threads(), ppo_threads)
        core.on_stage(core.stage)
    live = _live(rerun, run, "learner")
    if live is not None:
        log = _with_events(core, log, live)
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
              settings: ZenohSettings | None = None, rerun: str | None = None, device="cpu",
              record_episodes: str | None = None):
    import torch

    torch.set_num_threads(1)
    settings = settings or ZenohSettings(connect=[connect])
    transport = ZenohTransport(settings)
    stop = threading.Event()
    signal.signal(signal.SIGTERM, lambda *_: stop.set())
    worker = ActorWorker(transport, ActorCore(cfg, house, run, actor_id, seed=seed, device=device),
                         live=_live(rerun, run, actor_id), record=_episode_recorder(record_episodes, cfg))
    try:
        worker.run(stop)
    except KeyboardInterrupt:
        pass
    finally:
        worker.close()
        transport.close()


def actor_seed(seed: int, i: int, restarts: int = 0) -> int:
    """The seed of actor i (after `restarts` restarts of it) in a run seeded `seed`: 1000 + 17 i + 100003 seed +
    10000019 restarts, distinct across actors, restarts and run seeds (for i < 5882 and seed < 100; seed 0 and no
    restart give 1000 + 17 i, the seeds of runs made before the run seed reached actors)."""
    return 1000 + 17 * i + 100_003 * seed + 10_000_019 * restarts


EXIT_BUDGET_SPENT = 4
"""`selfnav train`'s exit code when an actor spent its restart budget."""
EXIT_ADDRESS_IN_USE = 98
"""`selfnav learner`'s exit code when its listen endpoint is taken (as errno EADDRINUSE)."""
EXIT_STOPPED = 130
"""`selfnav train`'s exit code when Ctrl-C or SIGTERM stopped the run (the learner checkpointed; --resume goes on)."""


class AddressInUse(RuntimeError):
    """The learner's listen endpoint is held by another process."""


class RestartBudgetSpent(RuntimeError):
    """An actor crashed more often than the launcher's restart budget allows."""


class ActorPool:
    """The launcher's actors: started through `spawn(i, seed, extra_args)` (a Popen-like object with poll()). A
    crashed actor (exit code not 0) is restarted with a fresh seed; each actor has its own budget of `max_restarts`
    restarts, given back in full when it had run `healthy_s` seconds before crashing. A crash past the budget raises
    RestartBudgetSpent (the launcher then stops the run and exits non-zero). An actor that exits with 0 (its learner
    finished or left) is not restarted."""

    def __init__(self, spawn, seed: int, max_restarts: int, log, live=lambda i: [], healthy_s: float = 600.0,
                 clock=time.monotonic):
        self.spawn, self.seed, self.max_restarts, self.log, self.live = spawn, seed, max_restarts, log, live
        self.healthy_s, self.clock = healthy_s, clock
        self.procs: dict[str, object] = {}
        self.starts: dict[str, int] = {}  # every start of an actor, for its seed
        self.budget_used: dict[str, int] = {}
        self.started_at: dict[str, float] = {}

    def start(self, i: int) -> None:
        aid = f"a{i}"
        n = self.starts.get(aid, 0)
        self.procs[aid] = self.spawn(i, actor_seed(self.seed, i, n), self.live(i))
        self.starts[aid], self.started_at[aid] = n + 1, self.clock()

    def check(self) -> None:
        """Restart the actors that crashed since the last check; RestartBudgetSpent past an actor's budget."""
        for aid, proc in list(self.procs.items()):
            rc = proc.poll()
            if rc is None or rc == 0:
                continue
            if self.clock() - self.started_at[aid] >= self.healthy_s:
                self.budget_used[aid] = 0
            used = self.budget_used.get(aid, 0)
            if used >= self.max_restarts:
                del self.procs[aid]
                raise RestartBudgetSpent(f"actor {aid} exited with {rc}: its restart budget is spent ({used} restarts "
                                         f"within {self.healthy_s:.0f} s of each other)")
            self.budget_used[aid] = used + 1
            self.log(f"actor {aid} exited with {rc}: restarting ({used + 1}/{self.max_restarts})")
            self.start(int(aid[1:]))


def _wait_listening(learner: subprocess.Popen, out: str, endpoint: str, timeout: float = 300.0) -> bool:
    """Wait until the learner says in the run log that it listens on `endpoint` (True) or exits (False)."""
    path, deadline = os.path.join(out, "log.txt"), time.monotonic() + timeout
    while time.monotonic() < deadline and learner.poll() is None:
        if os.path.exists(path) and f"learner listening on ['{endpoint}']" in open(path).read():
            return True
        time.sleep(0.1)
    return learner.poll() is None


def usable_cores() -> int:
    """The cores this process may run on (a container's or taskset's), else all of them."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)


def ppo_threads(learner_threads: int, n_actors: int, cores: int | None = None) -> int:
    """The learner's torch threads during the PPO stages when n_actors (one thread each) share this machine's cores:
    the cores the actors leave, at least 1, at most learner_threads. (R trains while the actors wait, so stage 1
    keeps learner_threads.) On 2 cores with 2 actors: 1 thread, the exploration stage 1.19x faster than with 2
    (docs/results/throughput_cpu_h2/)."""
    if cores is None:
        cores = usable_cores()
    return max(1, min(learner_threads, cores - n_actors))


def stage_threads(rnet_threads: int, ppo_threads: int):
    """A LearnerCore.on_stage hook: this process's torch threads follow the stage (rnet_threads for R, ppo_threads
    for the PPO stages)."""
    def on_stage(stage: str) -> None:
        torch.set_num_threads(rnet_threads if stage == "rnet" else ppo_threads)
    return on_stage


def launch(cfg_args: list[str], out: str, n_actors: int, run: str, endpoint: str | None = None,
           resume: bool = False, max_restarts: int = 10, log=None, progress: bool = True, init=None,
           rerun: str | None = None, seed: int = 0, auth: str | None = None,
           zenoh_config: str | None = None, device: str = "auto", actor_device: str = "cpu",
           record_episodes: str | None = None, learner_threads: int = 2) -> int:
    """Start the learner and n actor processes over Zenoh on this machine; restart actors that die; stop all on
    Ctrl-C or SIGTERM. cfg_args are the shared --preset/--house/... arguments; `seed` seeds the learner and, through
    `actor_seed`, every actor; `auth` is a credentials file for all of them (default: a fresh secret in
    OUT/auth.txt, kept on resume); device, actor_device: the learner's and the actors' --device; learner_threads: the
    learner's torch threads for R (each actor uses 1; see ppo_threads for the PPO stages). Returns the
    learner's exit code, or EXIT_STOPPED when Ctrl-C or SIGTERM stopped the run."""
    chosen = endpoint is None
    check_fresh(out, resume)
    os.makedirs(out, exist_ok=True)
    log = log or make_log(out)
    if auth is None:
        auth = os.path.join(out, "auth.txt")
        if not os.path.exists(auth):
            write_auth_file(auth)
    read_auth_file(auth)  # a malformed file is named before anything starts
    py, env = selfnav_argv(), selfnav_env()
    cfg_args = [*cfg_args, "--auth", auth] + (["--zenoh-config", zenoh_config] if zenoh_config else [])

    def start_learner(endpoint: str) -> subprocess.Popen:
        return subprocess.Popen(py + ["learner", *cfg_args, "--out", out, "--run", run, "--listen", endpoint, "--seed",
                                      str(seed), "--device", device, "--threads", str(learner_threads),
                                      "--ppo-threads", str(ppo_threads(learner_threads, n_actors))]
                                + (["--resume"] if resume else [])
                                + ([] if progress else ["--no-progress"])
                                + (["--init-from", init[0], "--init-stage", init[1]] if init else [])
                                + (["--rerun", rerun] if rerun and not rerun.endswith(".rrd") else []), env=env)

    def terminated(*_):
        raise KeyboardInterrupt  # SIGTERM (docker stop, a scheduler, kill) stops the run as Ctrl-C does

    learner, actors, budget_spent, stopped = None, None, False, False
    main_thread = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGTERM, terminated) if main_thread else None
    try:  # from here on a Ctrl-C or SIGTERM stops whatever has started
        for _ in range(3):  # a port found free can be taken before the learner binds it: then take another
            endpoint = free_endpoint() if chosen else endpoint
            learner = start_learner(endpoint)
            if _wait_listening(learner, out, endpoint) or not chosen or learner.returncode != EXIT_ADDRESS_IN_USE:
                break
            log(f"{endpoint} was taken before the learner could listen on it: trying another port")
        actors = ActorPool(lambda i, seed_i, live: subprocess.Popen(
            py + ["actor", *cfg_args, "--run", run, "--id", f"a{i}", "--connect", endpoint, "--seed", str(seed_i),
                  "--device", actor_device, *live], stdout=subprocess.DEVNULL, env=env), seed, max_restarts, log,
            live=lambda i: (["--rerun", rerun] if rerun and i == 0 and not rerun.endswith(".rrd") else [])
            + (["--record", record_episodes] if record_episodes and i == 0 else []))
        if learner.poll() is None:
            for i in range(n_actors):
                actors.start(i)
            log(f"launched learner (pid {learner.pid}) and {n_actors} actors on {endpoint}")
        while learner.poll() is None:
            actors.check()
            time.sleep(0.5)
    except KeyboardInterrupt:
        log("Ctrl-C or SIGTERM: stopping learner and actors")
        stopped = True
        if learner is not None:
            learner.send_signal(signal.SIGTERM)
    except RestartBudgetSpent as e:
        log(f"{e}: stopping learner and actors")
        learner.send_signal(signal.SIGTERM)
        budget_spent = True
    finally:
        if main_thread:
            signal.signal(signal.SIGTERM, previous)
        others = list(actors.procs.values()) if actors is not None else []
        for proc in others:
            if proc.poll() is None:
                proc.send_signal(signal.SIGTERM)
        deadline = time.time() + 20
        for proc in ([learner] if learner is not None else []) + others:
            try:
                proc.wait(timeout=max(0.1, deadline - time.time()))
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
    if learner is None or stopped:
        return EXIT_STOPPED
    return EXIT_BUDGET_SPENT if budget_spent else learner.returncode
