"""Training subcommands: `selfnav train` (a whole run on this machine) and the processes it starts, learner, actor
and router, for compose or by hand; and `selfnav auth`, the credentials they present."""

from __future__ import annotations

import json
import os
import sys
import time

from selfnav.cli.common import (actor_seed_arg, at_least_one, auth_args, cfg_args, cfg_argv, config_of, device_arg,
                                devices_of, init_args, init_of, rerun_arg, zenoh_settings)


def cmd_train(a) -> int:
    cfg = config_of(a)
    viewer = None
    if a.dashboard:
        from selfnav.dashboards.serve import start_viewer

        viewer = start_viewer()
        a.rerun = viewer.grpc_url
        print(f"dashboard: open {viewer.web_url}", flush=True)
    try:
        rc = _train(a, cfg)
        _print_summary(a, rc)
        if viewer is not None:
            print(f"dashboard: still served at {viewer.web_url}; Ctrl-C closes it", flush=True)
            if sys.stdin.isatty():
                while viewer.proc.poll() is None:
                    time.sleep(1)
    except KeyboardInterrupt:
        if viewer is None:
            raise
        rc = 0
    finally:
        if viewer is not None:
            viewer.close()
    return rc


def _train(a, cfg) -> int:
    """The run itself, in one process (debug) or as learner and actor processes; the learner's exit code."""
    import torch

    from selfnav.runtime.runs import launch, run_debug

    if a.mode == "debug":
        torch.set_num_threads(a.threads)
        device, actor_device = devices_of(a)
        run_debug(cfg, a.house, a.out, n_actors=a.actors, seed=a.seed, resume=a.resume,
                  progress=not a.no_progress, init=init_of(a), rerun=a.rerun, device=device, actor_device=actor_device,
                  record_episodes=a.record)
        rc = 0
    else:
        rc = launch(cfg_argv(a), a.out, a.actors, a.run, endpoint=a.endpoint, resume=a.resume,
                    progress=not a.no_progress, init=init_of(a), rerun=a.rerun, seed=a.seed,
                    max_restarts=a.max_restarts, auth=a.auth, zenoh_config=a.zenoh_config, device=a.device,
                    actor_device=a.actor_device, record_episodes=a.record, learner_threads=a.threads)
    return rc


def _print_summary(a, rc: int) -> None:
    from selfnav.runtime.summary import format_summary, run_summary

    s = run_summary(a.out)
    print(json.dumps({**s, "learner_exit_code": rc}) if a.json else format_summary(s, rc), flush=True)


def cmd_learner(a) -> int:
    import torch

    from selfnav.runtime.runs import EXIT_ADDRESS_IN_USE, AddressInUse, run_learner

    torch.set_num_threads(a.threads)
    listen = [] if a.listen in ("", "none") else [a.listen]
    mode = a.zenoh_mode or ("client" if not listen else "peer")  # a learner that only connects talks via a router
    settings = zenoh_settings(a, mode=mode, listen=listen, connect=a.connect or [])
    try:
        core = run_learner(config_of(a), a.house, a.out, a.run, a.listen, seed=a.seed, resume=a.resume,
                           progress=not a.no_progress, init=init_of(a), settings=settings, rerun=a.rerun,
                           device=devices_of(a)[0], ppo_threads=a.ppo_threads)
    except AddressInUse as e:
        print(f"selfnav learner: {e}", file=sys.stderr)
        return EXIT_ADDRESS_IN_USE
    return 0 if core.stage == "done" else 3


def cmd_actor(a) -> int:
    from selfnav.runtime.runs import run_actor

    import re
    import socket

    ident = a.id if a.id != "auto" else re.sub(r"[^A-Za-z0-9_.-]", "-", socket.gethostname())
    seed = actor_seed_arg(a.seed)
    print(f"actor {ident}: seed {seed}", file=sys.stderr)
    run_actor(config_of(a), a.house, a.run, ident, a.connect, seed=seed,
              settings=zenoh_settings(a, mode=a.zenoh_mode, connect=[a.connect]), rerun=a.rerun,
              device=devices_of(a)[0], record_episodes=a.record)
    return 0


def cmd_router(a) -> int:
    from selfnav.protocol.transport import ZenohTransport

    t = ZenohTransport(zenoh_settings(a, mode="router", listen=a.listen))
    print(f"zenoh router listening on {a.listen}; Ctrl-C to stop", file=sys.stderr)
    try:
        while True:
            time.sleep(1)
    except KeyboardInterrupt:
        t.close()
    return 0


def cmd_auth_new(a) -> int:
    from selfnav.protocol.transport import write_auth_file

    if os.path.exists(a.file) and not a.force:
        raise SystemExit(f"selfnav auth new: {a.file} exists (pass --force to replace it; every process of a run "
                         "must then get the new one)")
    write_auth_file(a.file)
    print(f"wrote {a.file} (one user:password entry, readable by you only): pass --auth {a.file} to every process")
    return 0


def add_commands(sub) -> None:
    """train, learner, actor, router and auth."""
    tr = sub.add_parser("train", help="train the three stages: a learner and N actors over Zenoh on this machine, "
                        "or everything in one process (--mode debug)")
    cfg_args(tr)
    tr.add_argument("--out", required=True, help="run folder (config, logs, checkpoints, metrics)")
    tr.add_argument("--actors", type=int, default=2, help="actor processes (default 2)")
    tr.add_argument("--mode", choices=("zenoh", "debug"), default="zenoh", help="zenoh (default) or debug")
    tr.add_argument("--run", default="run", help="run name in the key expressions (default 'run')")
    tr.add_argument("--endpoint", default=None, help="learner endpoint (default: a free port on 127.0.0.1)")
    tr.add_argument("--resume", action="store_true", help="continue from the run folder's latest checkpoint")
    tr.add_argument("--seed", type=int, default=0, help="run seed: the learner's, and the actors' through it "
                    "(default 0)")
    tr.add_argument("--threads", type=at_least_one, default=2,
                    help="the learner's torch threads: its process's (zenoh) or this process's (debug) (default 2)")
    tr.add_argument("--max-restarts", type=int, default=10, metavar="N",
                    help="restarts of each crashed actor before the run stops with exit code 3; an actor that ran 10 "
                    "minutes before crashing has its budget back (default 10)")
    tr.add_argument("--no-progress", action="store_true", help="no progress bar")
    tr.add_argument("--json", action="store_true", help="end with the summary as one JSON object (for scripts)")
    device_arg(tr, "auto", "the learner (R training, PPO updates)")
    device_arg(tr, "cpu", "each actor's batched inference", flag="--actor-device")
    auth_args(tr, train=True)
    init_args(tr)
    rerun_arg(tr)
    tr.add_argument("--record", default=None, metavar="DIR",
                    help="the first actor writes every 10th episode into DIR as an MCAP file in Foxglove's schemas "
                    "(camera, pose, SMB and graph, actions, rewards by source, goals)")
    tr.add_argument("--dashboard", action="store_true",
                    help="start a local Rerun web viewer on 127.0.0.1, print its address and stream the run to it "
                    "(kept open after the run until Ctrl-C when run from a terminal)")
    tr.set_defaults(fn=cmd_train)

    le = sub.add_parser("learner", help="the learner process (started by `selfnav train`, or by hand/compose)")
    cfg_args(le)
    le.add_argument("--out", required=True)
    le.add_argument("--run", default="run")
    le.add_argument("--listen", default="tcp/127.0.0.1:7447",
                    help="endpoint to listen on (default tcp/127.0.0.1:7447; 'none' to only connect)")
    le.add_argument("--connect", action="append", default=None, help="router endpoint(s) to connect to")
    le.add_argument("--zenoh-mode", choices=("peer", "client"), default=None,
                    help="peer (default when listening) or client (default with --listen none: via a router)")
    le.add_argument("--resume", action="store_true")
    le.add_argument("--seed", type=int, default=0)
    le.add_argument("--threads", type=at_least_one, default=2,
                    help="torch threads (default 2: R trains while actors wait)")
    le.add_argument("--ppo-threads", type=at_least_one, default=None, metavar="N",
                    help="torch threads during the PPO stages, when actors on the same cores are collecting "
                    "(default: --threads)")
    le.add_argument("--no-progress", action="store_true")
    device_arg(le, "auto", "the learner (R training, PPO updates)")
    auth_args(le)
    init_args(le)
    rerun_arg(le)
    le.set_defaults(fn=cmd_learner)

    ac = sub.add_parser("actor", help="an actor process: simulates envs and streams trajectories to the learner")
    cfg_args(ac)
    ac.add_argument("--run", default="run")
    ac.add_argument("--id", default="a0", help="actor id (letters, digits, _ - .); 'auto' uses the host name")
    ac.add_argument("--connect", default="tcp/127.0.0.1:7447", help="learner or router endpoint")
    ac.add_argument("--seed", default="1", help="an integer (default 1), or 'auto': a fresh seed from the OS, "
                    "logged (for replicas started alike)")
    device_arg(ac, "cpu", "this actor's batched inference (g, R and the policies)")
    ac.add_argument("--record", default=None, metavar="DIR",
                    help="write every 10th episode into DIR as an MCAP file in Foxglove's schemas")
    auth_args(ac)
    ac.add_argument("--zenoh-mode", choices=("peer", "client"), default="peer",
                    help="peer (default: straight to the learner) or client (through a router)")
    rerun_arg(ac)
    ac.set_defaults(fn=cmd_actor)

    ro = sub.add_parser("router", help="run a Zenoh router from Python (for a router topology)")
    ro.add_argument("--listen", action="append", default=None, help="endpoint(s) (default tcp/127.0.0.1:7447)")
    auth_args(ro)
    ro.set_defaults(fn=cmd_router)

    au = sub.add_parser("auth", help="credentials for Zenoh user/password authentication").add_subparsers(
        dest="sub", required=True, metavar="ACTION")
    an = au.add_parser("new", help="write a fresh credentials file (a random user:password entry, mode 600)")
    an.add_argument("file")
    an.add_argument("--force", action="store_true", help="replace an existing file")
    an.set_defaults(fn=cmd_auth_new)
