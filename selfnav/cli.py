"""The `selfnav` command line. Each subcommand has its own --help."""

from __future__ import annotations

import argparse
import json
import os
import sys
import time

from selfnav.agent.config import PRESETS  # config is plain dataclasses: cheap to import for --help


def _house_arg(p: argparse.ArgumentParser):
    p.add_argument("--seed", "--house", dest="house", default="0",
                   help="house seed (integer) or path to a HouseSpec JSON file (default 0)")
    p.add_argument("--rooms", type=int, default=None, help="rooms per floor (default: drawn from 5..8)")
    p.add_argument("--floors", type=int, default=1, choices=(1, 2), help="number of floors (default 1)")


def cmd_house_show(a) -> int:
    from selfnav.sim.show import house_show

    print(json.dumps(house_show(a.house, a.out, width=a.width, height=a.height, n_rooms=a.rooms, n_floors=a.floors,
                                n_views=a.views), indent=1))
    return 0


def cmd_bench_env(a) -> int:
    from selfnav.runtime.bench import bench_env

    res = bench_env(house=int(a.house) if str(a.house).isdigit() else a.house, steps=a.steps)
    if a.json:
        print(json.dumps(res, indent=1))
    else:
        for k, v in res.items():
            print(f"{k}: {v}")
    return 0


def _preset_cfg(name: str):
    from selfnav.agent.config import preset

    return preset(name)


def cmd_rnet_train(a) -> int:
    import torch

    from selfnav.learner.rnet_job import train_job

    torch.set_num_threads(a.threads)
    cfg = _config(a)
    walks, read = None, None
    if a.from_mcap:
        from selfnav.dashboards.mcap_record import walks_from_recordings

        problems: list[str] = []
        for path in a.from_mcap:
            if not os.path.exists(path):
                raise SystemExit(f"selfnav rnet train: --from-mcap {path}: no such file")
        walks, read = walks_from_recordings(a.from_mcap, problems)
        for p in problems:
            print(f"selfnav rnet train: {p}; training on what came before", file=sys.stderr)
        if not walks:
            raise SystemExit(f"selfnav rnet train: no complete random walk in {', '.join(a.from_mcap)} (record stage "
                             "1 of a run with `selfnav record`)")
        read = {**read, "problems": problems}
    try:
        res = train_job(a.house, cfg, a.out, seed=a.seed, resume=a.resume, walks=walks)
    except ValueError as e:
        raise SystemExit(f"selfnav rnet train: {e}")
    last = res["history"][-1] if res["history"] else {}
    print(json.dumps({"out": res["out"], "frames": res["frames"], "sampler": res["sampler"], "last_epoch": last,
                      **({"from_mcap": read} if read else {})}))
    return 0


def cmd_rnet_eval(a) -> int:
    import torch

    from selfnav.learner.rnet_job import eval_job, format_eval

    torch.set_num_threads(a.threads)
    res = eval_job(a.run, seed=a.seed, quiet=a.json)
    print(json.dumps(res, indent=1) if a.json else format_eval(res))
    return 0


def cmd_bench_agent(a) -> int:
    from selfnav.runtime.bench import bench_agent

    res = bench_agent(presets=tuple(a.presets.split(",")), threads=a.threads)
    print(json.dumps(res, indent=1) if a.json else res)
    return 0


def _at_least_one(text: str) -> int:
    """argparse type of a count such as torch threads: a whole number >= 1."""
    try:
        n = int(text)
    except ValueError:
        n = 0
    if n < 1:
        raise argparse.ArgumentTypeError(f"must be a whole number of at least 1, got {text!r}")
    return n


def _cfg_args(p: argparse.ArgumentParser):
    p.add_argument("--preset", default="cpu", choices=PRESETS, help="config preset (default cpu)")
    p.add_argument("--house", default="0", help="house seed or spec JSON path (default 0)")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="SECTION.FIELD=VALUE",
                   help="override one config field, e.g. --set stages.explore_updates=5 (repeatable; the environment "
                   "variable SELFNAV_SET holds more, space-separated, applied first)")


SET_ENV = "SELFNAV_SET"
"""Overrides from the environment, space-separated SECTION.FIELD=VALUE items applied before --set: for launches
whose command lines are fixed (compose's SET in deploy/.env)."""


def _config(a):
    import shlex

    from selfnav.agent.config import apply_overrides

    try:
        return apply_overrides(_preset_cfg(a.preset), shlex.split(os.environ.get(SET_ENV, "")) + a.overrides)
    except ValueError as e:
        raise SystemExit(f"invalid configuration: {e}")


def _cfg_argv(a) -> list[str]:
    out = ["--preset", a.preset, "--house", str(a.house)]
    for o in a.overrides:
        out += ["--set", o]
    return out


def _init(a):
    if not a.init_from:
        return None
    if not os.path.exists(a.init_from):
        raise SystemExit(f"--init-from {a.init_from}: no such checkpoint")
    return (a.init_from, a.init_stage)


def _rerun_arg(p):
    p.add_argument("--rerun", default=None, metavar="TARGET",
                   help="live Rerun logging: a rerun+http:// URL of a viewer (e.g. from `rerun --serve-web --bind "
                   "127.0.0.1`), or a .rrd file (debug mode)")


def _device_arg(p, default: str, what: str, flag: str = "--device"):
    p.add_argument(flag, default=default, metavar="DEVICE",
                   help=f"where {what} runs: auto (CUDA when torch sees a GPU, else the CPU), cpu, cuda or cuda:N "
                   f"(default {default})")


def _devices(a) -> tuple:
    """The torch devices of --device (and --actor-device), checked before anything starts."""
    from selfnav.agent.device import resolve_device

    return tuple(resolve_device(getattr(a, k), "--" + k.replace("_", "-")) for k in ("device", "actor_device")
                 if hasattr(a, k))


def _auth_arg(p, train: bool = False):
    extra = (" (default: a fresh secret in RUN/auth.txt for the processes this command starts)" if train else
             " (default: none; give every process of a run the same file)")
    p.add_argument("--auth", default=None, metavar="FILE",
                   help="Zenoh user/password authentication: FILE holds user:password lines; this process presents "
                   "the first and admits only peers that present one of them" + extra)
    p.add_argument("--zenoh-config", default=None, metavar="FILE",
                   help="a JSON object of further zenoh config entries, key path -> value, e.g. "
                   '{"transport/link/tls/root_ca_certificate": "ca.pem"} with tls/ endpoints (deploy/README.md)')


def _zenoh(a, **kw):
    """The ZenohSettings of a process: kw (mode, listen, connect) plus its --auth and --zenoh-config files."""
    from selfnav.protocol.transport import ZenohSettings, read_zenoh_extra

    extra = read_zenoh_extra(a.zenoh_config) if a.zenoh_config else {}
    return ZenohSettings(**kw, auth_file=a.auth, extra_json5=extra)


def _init_args(p):
    p.add_argument("--init-from", default=None, metavar="CHECKPOINT",
                   help="start from another run's checkpoint (its R, and its exploration policy for navigate)")
    p.add_argument("--init-stage", default="navigate", choices=("explore", "navigate"),
                   help="the stage to start at with --init-from (default navigate)")


def cmd_train(a) -> int:
    cfg = _config(a)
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
        device, actor_device = _devices(a)
        run_debug(cfg, a.house, a.out, n_actors=a.actors, seed=a.seed, resume=a.resume,
                  progress=not a.no_progress, init=_init(a), rerun=a.rerun, device=device, actor_device=actor_device,
                  record_episodes=a.record)
        rc = 0
    else:
        rc = launch(_cfg_argv(a), a.out, a.actors, a.run, endpoint=a.endpoint, resume=a.resume,
                    progress=not a.no_progress, init=_init(a), rerun=a.rerun, seed=a.seed,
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
    settings = _zenoh(a, mode=mode, listen=listen, connect=a.connect or [])
    try:
        core = run_learner(_config(a), a.house, a.out, a.run, a.listen, seed=a.seed, resume=a.resume,
                           progress=not a.no_progress, init=_init(a), settings=settings, rerun=a.rerun,
                           device=_devices(a)[0], ppo_threads=a.ppo_threads)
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
    run_actor(_config(a), a.house, a.run, ident, a.connect, seed=seed,
              settings=_zenoh(a, mode=a.zenoh_mode, connect=[a.connect]), rerun=a.rerun, device=_devices(a)[0],
              record_episodes=a.record)
    return 0


def actor_seed_arg(text: str) -> int:
    """--seed of an actor: an integer, or 'auto' for a fresh one from the OS (replicas started alike, e.g. by
    compose, then walk apart, and so does a restarted container)."""
    if text == "auto":
        return int.from_bytes(os.urandom(4), "little") & 0x7FFFFFFF
    try:
        return int(text)
    except ValueError:
        raise SystemExit(f"--seed must be an integer or 'auto', got {text!r}") from None


def cmd_router(a) -> int:
    from selfnav.protocol.transport import ZenohTransport

    t = ZenohTransport(_zenoh(a, mode="router", listen=a.listen))
    print(f"zenoh router listening on {a.listen}; Ctrl-C to stop", file=sys.stderr)
    try:
        while True:
            time.sleep(1)
    except KeyboardInterrupt:
        t.close()
    return 0


def cmd_bench_system(a) -> int:
    from selfnav.runtime.bench_system import bench_system

    res = bench_system(preset=a.preset, house=a.house, window=a.window, train=not a.no_train)
    print(json.dumps(res, indent=1) if a.json else res)
    return 0


def cmd_bench_feed(a) -> int:
    from selfnav.runtime.feed import feed_report

    try:
        res = feed_report(a.run, window=a.window)
    except ValueError as e:
        raise SystemExit(f"selfnav bench feed: {e}")
    if a.json:
        print(json.dumps(res, indent=1))
    else:
        for stage, r in res["stages"].items():
            print(f"{stage}: the learner consumes {r['learner_steps_per_s']} steps/s ({r['steps_per_update']} steps "
                  f"per update, {r['update_s_median']} s each); one actor collects {r['actor_steps_per_s']} steps/s; "
                  f"one learner feeds {r['actors_one_learner_feeds']} actors")
    return 0


def cmd_bench_dashboard(a) -> int:
    from selfnav.runtime.feed import dashboard_cost

    res = dashboard_cost(a.preset, a.house, window=a.window, repeats=a.repeats)
    print(json.dumps(res, indent=1) if a.json else
          f"actor steps/s with the live dashboard over without: {res['on_over_off']} (median of {a.repeats} "
          f"{a.window:.0f} s windows each: {res['on_steps_per_s']} vs {res['off_steps_per_s']})")
    return 0


def cmd_bench_soak(a) -> int:
    from selfnav.runtime.soak import soak

    res = soak(preset=a.preset, house=a.house, minutes=a.minutes, actors=a.actors, sample_s=a.sample_s, out=a.out)
    print(json.dumps(res["summary"] | {"out": res["out"]}, indent=1) if a.json else
          f"{res['out']}: {json.dumps(res['summary'])}")
    return 0


def cmd_eval(a) -> int:
    import torch

    from selfnav.evaluation.run_eval import eval_run

    torch.set_num_threads(a.threads)
    recorders = []
    if a.rerun:
        from selfnav.dashboards.eval_view import EvalRecorder

        recorders.append(EvalRecorder(a.rerun, os.path.basename(os.path.abspath(a.run))))
    if a.record:
        from selfnav.dashboards.foxglove_record import FoxgloveEval
        from selfnav.evaluation.run_eval import agent_cfg

        recorders.append(FoxgloveEval(a.record, agent_cfg(a.run).to_dict()))
    from selfnav.evaluation.episodes import Observers

    try:
        res = eval_run(a.run, eval_set=a.eval_set, n_goals=a.goals, seed=a.seed, random_baseline=a.random,
                       quiet=a.json, observer=Observers(*recorders) if recorders else None, checkpoint=a.checkpoint,
                       goal_blind=a.goal_blind)
    except ValueError as e:  # flags that exclude each other, an eval set of another house
        raise SystemExit(f"selfnav eval: {e}")
    finally:
        for r in recorders:
            r.close()
    if a.json:
        print(json.dumps({k: v for k, v in res.items() if k != "goals"}, indent=1))
    else:
        print(f"{res['method']}: success {res['success']:.3f}  SPL {res['spl']:.3f}  coverage {res['coverage_m2']:.1f} m2"
              f"  ({res['n_goals']} goals, {res['episodes']} episodes)")
    return 0


def cmd_graph(a) -> int:
    import torch

    from selfnav.evaluation.graph_fidelity import format_graph_report, graph_report

    torch.set_num_threads(a.threads)
    if a.episodes < 1:
        raise SystemExit(f"selfnav graph: --episodes must be at least 1, got {a.episodes}")
    res = graph_report(a.run, episodes=a.episodes, seed=a.seed)
    print(json.dumps(res, indent=1) if a.json else format_graph_report(res))
    return 0


def cmd_reproduce(a) -> int:
    import torch

    from selfnav.runtime.repro_archive import ArchiveMismatch
    from selfnav.runtime.runs import usable_cores
    from selfnav.runtime.reproduce import StaleRunError, reproduce

    torch.set_num_threads(a.threads)
    houses = [h.strip() for h in a.houses.split(",") if h.strip()]
    if a.seeds < 1:
        raise SystemExit(f"selfnav reproduce: --seeds must be at least 1, got {a.seeds}")
    try:
        rep = reproduce(a.preset, houses, a.out, mode=a.mode, actors=a.actors, overrides=a.overrides, seeds=a.seeds,
                        report_only=a.report_only, archive=a.archive,
                        eval_workers=a.eval_workers or usable_cores())
    except (StaleRunError, ArchiveMismatch) as e:
        raise SystemExit(f"selfnav reproduce: {e}")
    print(json.dumps({"out": a.out, "spl_mean": {m: v["mean"] for m, v in rep["table"]["spl"].items()},
                      "coverage_mean": {m: v["mean"] for m, v in rep["coverage_m2"].items()}}, indent=1))
    return 0


def cmd_dashboard(a) -> int:
    from selfnav.dashboards.blueprint import save_blueprint
    from selfnav.dashboards.rerun_view import record_run

    res = record_run(a.run, out_rrd=a.out, steps=a.steps, serve=a.serve)
    if a.out:
        res["blueprint"] = save_blueprint(os.path.splitext(a.out)[0] + ".rbl")
    print(json.dumps(res))
    if a.serve:
        print("serving the Rerun web viewer on 127.0.0.1; Ctrl-C to stop", file=sys.stderr)
        try:
            while True:
                time.sleep(1)
        except KeyboardInterrupt:
            pass
    return 0


def cmd_auth_new(a) -> int:
    from selfnav.protocol.transport import write_auth_file

    if os.path.exists(a.file) and not a.force:
        raise SystemExit(f"selfnav auth new: {a.file} exists (pass --force to replace it; every process of a run "
                         "must then get the new one)")
    write_auth_file(a.file)
    print(f"wrote {a.file} (one user:password entry, readable by you only): pass --auth {a.file} to every process")
    return 0


def cmd_record(a) -> int:
    from selfnav.dashboards.mcap_record import record_live
    from selfnav.protocol.transport import ZenohTransport

    print(f"recording selfnav/{a.run}/** to {a.out}; Ctrl-C to stop", file=sys.stderr)
    res = record_live(ZenohTransport(_zenoh(a, mode=a.zenoh_mode, connect=[a.connect])), a.run, a.out,
                      seconds=a.seconds)
    print(json.dumps(res))
    return 0


def cmd_replay(a) -> int:
    from selfnav.dashboards.mcap_record import summarize

    if not os.path.exists(a.file):
        raise SystemExit(f"selfnav replay: {a.file}: no such file")
    problems: list[str] = []
    res = summarize(a.file, problems)
    print(json.dumps({**res, "problems": problems}, indent=1) if a.json else
          f"{res['messages']} messages: {res['by_type']}")
    for p in problems:
        print(f"selfnav replay: {p}", file=sys.stderr)
    return 2 if problems else 0


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="selfnav", description="Self-supervised visual navigation in generated "
                                 "PyBullet houses (Mezghani et al.): houses, training, evaluation, benchmarks.")
    sub = ap.add_subparsers(dest="cmd", required=True, metavar="COMMAND")

    house = sub.add_parser("house", help="generate and inspect houses").add_subparsers(dest="sub", required=True,
                                                                                        metavar="ACTION")
    show = house.add_parser("show", help="write a top-down map PNG per floor, a strip of first-person views and "
                            "the spec JSON")
    _house_arg(show)
    show.add_argument("--out", required=True, help="output folder")
    show.add_argument("--views", type=int, default=8, help="number of first-person views (default 8)")
    show.add_argument("--width", type=int, default=160)
    show.add_argument("--height", type=int, default=120)
    show.set_defaults(fn=cmd_house_show)

    rnet = sub.add_parser("rnet", help="stage 1: the reachability network R").add_subparsers(dest="sub",
                                                                                           required=True,
                                                                                           metavar="ACTION")
    rt = rnet.add_parser("train", help="collect random walks in one house and train R on their frame pairs")
    _cfg_args(rt)
    rt.add_argument("--out", required=True, help="run folder (config, weights, checkpoints, history)")
    rt.add_argument("--seed", type=int, default=0)
    rt.add_argument("--resume", action="store_true", help="continue from the folder's last epoch checkpoint")
    rt.add_argument("--threads", type=_at_least_one, default=2, help="torch CPU threads (default 2)")
    rt.add_argument("--from-mcap", nargs="+", default=None, metavar="FILE",
                    help="train on the random walks recorded in these wire recordings (`selfnav record` during stage "
                    "1) instead of walking the house; a truncated file gives what came before it")
    rt.set_defaults(fn=cmd_rnet_train)
    rv = rnet.add_parser("eval", help="accuracy and ROC AUC of R on fresh random walks (temporal and geodesic labels)")
    rv.add_argument("run", help="a folder written by `selfnav rnet train`, or a `selfnav train` run past stage 1")
    rv.add_argument("--seed", type=int, default=12345, help="seed of the fresh walks (default 12345)")
    rv.add_argument("--json", action="store_true", help="print JSON")
    rv.add_argument("--threads", type=_at_least_one, default=2)
    rv.set_defaults(fn=cmd_rnet_eval)

    tr = sub.add_parser("train", help="train the three stages: a learner and N actors over Zenoh on this machine, "
                        "or everything in one process (--mode debug)")
    _cfg_args(tr)
    tr.add_argument("--out", required=True, help="run folder (config, logs, checkpoints, metrics)")
    tr.add_argument("--actors", type=int, default=2, help="actor processes (default 2)")
    tr.add_argument("--mode", choices=("zenoh", "debug"), default="zenoh", help="zenoh (default) or debug")
    tr.add_argument("--run", default="run", help="run name in the key expressions (default 'run')")
    tr.add_argument("--endpoint", default=None, help="learner endpoint (default: a free port on 127.0.0.1)")
    tr.add_argument("--resume", action="store_true", help="continue from the run folder's latest checkpoint")
    tr.add_argument("--seed", type=int, default=0, help="run seed: the learner's, and the actors' through it "
                    "(default 0)")
    tr.add_argument("--threads", type=_at_least_one, default=2,
                    help="the learner's torch threads: its process's (zenoh) or this process's (debug) (default 2)")
    tr.add_argument("--max-restarts", type=int, default=10, metavar="N",
                    help="restarts of each crashed actor before the run stops with exit code 3; an actor that ran 10 "
                    "minutes before crashing has its budget back (default 10)")
    tr.add_argument("--no-progress", action="store_true", help="no progress bar")
    tr.add_argument("--json", action="store_true", help="end with the summary as one JSON object (for scripts)")
    _device_arg(tr, "auto", "the learner (R training, PPO updates)")
    _device_arg(tr, "cpu", "each actor's batched inference", flag="--actor-device")
    _auth_arg(tr, train=True)
    _init_args(tr)
    _rerun_arg(tr)
    tr.add_argument("--record", default=None, metavar="DIR",
                    help="the first actor writes every 10th episode into DIR as an MCAP file in Foxglove's schemas "
                    "(camera, pose, SMB and graph, actions, rewards by source, goals)")
    tr.add_argument("--dashboard", action="store_true",
                    help="start a local Rerun web viewer on 127.0.0.1, print its address and stream the run to it "
                    "(kept open after the run until Ctrl-C when run from a terminal)")
    tr.set_defaults(fn=cmd_train)

    le = sub.add_parser("learner", help="the learner process (started by `selfnav train`, or by hand/compose)")
    _cfg_args(le)
    le.add_argument("--out", required=True)
    le.add_argument("--run", default="run")
    le.add_argument("--listen", default="tcp/127.0.0.1:7447",
                    help="endpoint to listen on (default tcp/127.0.0.1:7447; 'none' to only connect)")
    le.add_argument("--connect", action="append", default=None, help="router endpoint(s) to connect to")
    le.add_argument("--zenoh-mode", choices=("peer", "client"), default=None,
                    help="peer (default when listening) or client (default with --listen none: via a router)")
    le.add_argument("--resume", action="store_true")
    le.add_argument("--seed", type=int, default=0)
    le.add_argument("--threads", type=_at_least_one, default=2,
                    help="torch threads (default 2: R trains while actors wait)")
    le.add_argument("--ppo-threads", type=_at_least_one, default=None, metavar="N",
                    help="torch threads during the PPO stages, when actors on the same cores are collecting "
                    "(default: --threads)")
    le.add_argument("--no-progress", action="store_true")
    _device_arg(le, "auto", "the learner (R training, PPO updates)")
    _auth_arg(le)
    _init_args(le)
    _rerun_arg(le)
    le.set_defaults(fn=cmd_learner)

    ac = sub.add_parser("actor", help="an actor process: simulates envs and streams trajectories to the learner")
    _cfg_args(ac)
    ac.add_argument("--run", default="run")
    ac.add_argument("--id", default="a0", help="actor id (letters, digits, _ - .); 'auto' uses the host name")
    ac.add_argument("--connect", default="tcp/127.0.0.1:7447", help="learner or router endpoint")
    ac.add_argument("--seed", default="1", help="an integer (default 1), or 'auto': a fresh seed from the OS, "
                    "logged (for replicas started alike)")
    _device_arg(ac, "cpu", "this actor's batched inference (g, R and the policies)")
    ac.add_argument("--record", default=None, metavar="DIR",
                    help="write every 10th episode into DIR as an MCAP file in Foxglove's schemas")
    _auth_arg(ac)
    ac.add_argument("--zenoh-mode", choices=("peer", "client"), default="peer",
                    help="peer (default: straight to the learner) or client (through a router)")
    _rerun_arg(ac)
    ac.set_defaults(fn=cmd_actor)

    ro = sub.add_parser("router", help="run a Zenoh router from Python (for a router topology)")
    ro.add_argument("--listen", action="append", default=None, help="endpoint(s) (default tcp/127.0.0.1:7447)")
    _auth_arg(ro)
    ro.set_defaults(fn=cmd_router)

    ev = sub.add_parser("eval", help="coverage, success and SPL of a trained run on an eval set")
    ev.add_argument("run", help="a run folder written by `selfnav train`")
    ev.add_argument("--eval-set", default=None, help="eval set file (default RUN/evalset.npz, made if missing)")
    ev.add_argument("--goals", type=int, default=None, help="goals when making an eval set (default by preset)")
    ev.add_argument("--random", action="store_true", help="evaluate the Random baseline on this run's house instead")
    ev.add_argument("--goal-blind", action="store_true",
                    help="navigate with the run's exploration policy, never shown the goal (a reference: how much of "
                    "the score comes from moving as the explorer does); the result goes to RUN/eval_goal_blind.json")
    ev.add_argument("--checkpoint", default=None, metavar="FILE",
                    help="evaluate this checkpoint's policies (e.g. RUN/checkpoints/curve_00020.pt) instead of the final "
                    "ones; the result goes to RUN/eval_<name>.json")
    ev.add_argument("--seed", type=int, default=0)
    ev.add_argument("--threads", type=_at_least_one, default=2)
    ev.add_argument("--json", action="store_true")
    ev.add_argument("--rerun", default=None, metavar="TARGET",
                    help="record every goal (views, goal view, path, result) to FILE.rrd or a rerun+http:// viewer")
    ev.add_argument("--record", default=None, metavar="DIR",
                    help="write each navigation episode as an MCAP file in Foxglove's schemas into DIR "
                    "(camera, pose, goal images, actions; Foxglove and Rerun open them)")
    ev.set_defaults(fn=cmd_eval)

    gr = sub.add_parser("graph", help="how well a run's memory graph measures distance (the dense reward's "
                        "signal): SMB size, rank correlation with geodesic distance, localisation error")
    gr.add_argument("run", help="a run folder written by `selfnav train`")
    gr.add_argument("--episodes", type=int, default=3, help="exploration episodes from the entrance (default 3)")
    gr.add_argument("--seed", type=int, default=0)
    gr.add_argument("--threads", type=_at_least_one, default=1)
    gr.add_argument("--json", action="store_true", help="print JSON (every episode and the means)")
    gr.set_defaults(fn=cmd_graph)

    rp = sub.add_parser("reproduce", help="train and evaluate every method on every house; write report.md/json "
                        "and plots")
    rp.add_argument("--preset", default="cpu", choices=PRESETS, help="config preset of every method (default cpu)")
    rp.add_argument("--houses", default="0", help="comma-separated house seeds (default 0)")
    rp.add_argument("--out", required=True, help="output folder (finished parts are reused when rerun)")
    rp.add_argument("--mode", choices=("zenoh", "debug"), default="zenoh",
                    help="train each method as learner + actors over Zenoh (default) or in one process")
    rp.add_argument("--actors", type=int, default=2, help="actor processes per training run (default 2)")
    rp.add_argument("--seeds", type=int, default=1, help="train every learned method with run seeds 0..N-1 (default "
                    "1); the report averages them, its errors include the seed-to-seed spread")
    rp.add_argument("--set", dest="overrides", action="append", default=[], metavar="SECTION.FIELD=VALUE",
                    help="override one config field for every method (repeatable)")
    rp.add_argument("--report-only", action="store_true", help="train and evaluate nothing: write the report of the "
                    "house/seed pairs already evaluated in full (for a reproduction still running or stopped)")
    rp.add_argument("--threads", type=_at_least_one, default=2,
                    help="torch CPU threads of this process: SPTM, debug-mode training (default 2)")
    rp.add_argument("--eval-workers", type=_at_least_one, default=None, metavar="N",
                    help="evaluations run at once, in processes of one torch thread each (default: one per core)")
    rp.add_argument("--archive", metavar="DIR", default=None,
                    help="keep each finished house and seed's small results (evaluations, curves, R's figures, "
                    "timings) in DIR too, and take from DIR those --out lacks: a reproduction split over sessions "
                    "or machines goes on from its finished seeds; DIR is itself an --out for --report-only")
    rp.set_defaults(fn=cmd_reproduce)

    db = sub.add_parser("dashboard", help="a Rerun recording of a run: training curves, the map, one episode of "
                        "the trained agent with its path, SMB entries and memory graph")
    db.add_argument("run", help="a finished run folder")
    db.add_argument("--out", default=None, help="write the recording to this .rrd file")
    db.add_argument("--serve", action="store_true", help="serve it live in the Rerun web viewer")
    db.add_argument("--steps", type=int, default=None, help="episode steps (default: the preset's exploration)")
    db.set_defaults(fn=cmd_dashboard)

    au = sub.add_parser("auth", help="credentials for Zenoh user/password authentication").add_subparsers(
        dest="sub", required=True, metavar="ACTION")
    an = au.add_parser("new", help="write a fresh credentials file (a random user:password entry, mode 600)")
    an.add_argument("file")
    an.add_argument("--force", action="store_true", help="replace an existing file")
    an.set_defaults(fn=cmd_auth_new)

    rc = sub.add_parser("record", help="record a live run's wire traffic to MCAP (one channel per key)")
    rc.add_argument("--run", default="run")
    rc.add_argument("--connect", default="tcp/127.0.0.1:7447", help="learner or router endpoint")
    rc.add_argument("--zenoh-mode", choices=("peer", "client"), default="peer")
    rc.add_argument("--out", required=True, help="MCAP file")
    rc.add_argument("--seconds", type=float, default=None, help="stop after this long (default: Ctrl-C)")
    _auth_arg(rc)
    rc.set_defaults(fn=cmd_record)
    rp2 = sub.add_parser("replay", help="read an MCAP recording back, validating every message")
    rp2.add_argument("file")
    rp2.add_argument("--json", action="store_true")
    rp2.set_defaults(fn=cmd_replay)

    bench = sub.add_parser("bench", help="benchmarks that print ratios").add_subparsers(dest="sub", required=True,
                                                                                        metavar="TARGET")
    be = bench.add_parser("env", help="render vs step throughput at 160x120 and 64x64, and two-process speed-up")
    be.add_argument("--house", default="0", help="house seed (default 0)")
    be.add_argument("--steps", type=int, default=600, help="steps per measurement (default 600)")
    be.add_argument("--json", action="store_true", help="print JSON")
    be.set_defaults(fn=cmd_bench_env)
    ba = bench.add_parser("agent", help="actor step (g, novelty at 100/500 entries, policy) and PPO throughput")
    ba.add_argument("--presets", default="tiny,cpu,paper", help="comma-separated presets (default tiny,cpu,paper)")
    ba.add_argument("--threads", type=_at_least_one, default=1, help="torch threads (an actor uses 1; default 1)")
    ba.add_argument("--json", action="store_true")
    ba.set_defaults(fn=cmd_bench_agent)
    bk = bench.add_parser("soak", help="a training run held for M minutes: memory of every process, steps/s and "
                          "drops over time (soak.json, soak.png)")
    bk.add_argument("--preset", choices=PRESETS, default="quick")
    bk.add_argument("--house", default="0")
    bk.add_argument("--minutes", type=float, default=30.0)
    bk.add_argument("--actors", type=int, default=2)
    bk.add_argument("--sample-s", type=float, default=10.0, help="seconds between samples (default 10)")
    bk.add_argument("--out", default=None, help="folder for soak.json, soak.png and the run (default: a temp dir)")
    bk.add_argument("--json", action="store_true")
    bk.set_defaults(fn=cmd_bench_soak)
    bf = bench.add_parser("feed", help="how many actors one learner feeds: a run's update time per stage against one "
                          "actor's collection rate (measured now, on the run's config, house and weights)")
    bf.add_argument("run", help="a run folder (its metrics.jsonl records time/update_s)")
    bf.add_argument("--window", type=float, default=20.0, help="seconds of actor collection measured per stage")
    bf.add_argument("--json", action="store_true")
    bf.set_defaults(fn=cmd_bench_feed)
    bd = bench.add_parser("dashboard", help="one actor's steps/s with the live dashboard on (streaming to a local "
                          "web viewer) over off")
    bd.add_argument("--preset", default="cpu", choices=PRESETS)
    bd.add_argument("--house", default="0")
    bd.add_argument("--window", type=float, default=20.0, help="seconds per measurement (default 20)")
    bd.add_argument("--repeats", type=int, default=3, help="alternations of off and on (default 3)")
    bd.add_argument("--json", action="store_true")
    bd.set_defaults(fn=cmd_bench_dashboard)
    bs = bench.add_parser("system", help="collection steps/s (debug, 1 and 2 Zenoh actors), exploration and "
                          "navigation stage steps/s over the env and g alone, weight broadcast latency")
    bs.add_argument("--preset", default="quick", choices=PRESETS)
    bs.add_argument("--house", default="0")
    bs.add_argument("--window", type=float, default=20.0, help="seconds measured per setting (default 20)")
    bs.add_argument("--no-train", action="store_true", help="skip the exploration-stage run")
    bs.add_argument("--json", action="store_true")
    bs.set_defaults(fn=cmd_bench_system)
    return ap


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    from selfnav.agent.device import DeviceError
    from selfnav.protocol.transport import AuthFileError, ConnectError
    from selfnav.runtime.runs import check_fresh

    if args.cmd in ("train", "learner"):
        try:
            check_fresh(args.out, args.resume)
        except ValueError as e:
            raise SystemExit(f"selfnav {args.cmd}: {e}")
    if hasattr(args, "device"):
        try:
            _devices(args)
        except DeviceError as e:
            raise SystemExit(f"selfnav {args.cmd}: {e}")
    if getattr(args, "cmd", None) == "router" and not args.listen:
        args.listen = ["tcp/127.0.0.1:7447"]
    try:
        return args.fn(args) or 0
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except FileNotFoundError as e:  # a missing run folder, checkpoint or eval set: name it, no traceback
        print(f"selfnav {args.cmd}: {e}", file=sys.stderr)
        return 2
    except (AuthFileError, ConnectError) as e:  # credentials, or nobody to talk to
        print(f"selfnav {args.cmd}: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
