"""Subcommands on runs and their results: evaluation, the memory graph, the whole reproduction, the dashboard,
and wire recordings."""

from __future__ import annotations

import json
import os
import sys
import time

from selfnav.agent.config import PRESETS
from selfnav.cli.common import at_least_one, auth_args, zenoh_settings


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
                       goal_blind=a.goal_blind, greedy=a.greedy, wrong_goals=a.wrong_goals)
    except ValueError as e:  # flags that exclude each other, an eval set of another house
        raise SystemExit(f"selfnav eval: {e}")
    finally:
        for r in recorders:
            r.close()
    if a.json:
        print(json.dumps({k: v for k, v in res.items() if k != "goals"}, indent=1))
    else:
        print(f"{res['method']}: success {res['success']:.3f}  SPL {res['spl']:.3f}  "
              f"coverage {res['coverage_m2']:.1f} m2  ({res['n_goals']} goals, {res['episodes']} episodes)")
    return 0


def cmd_graph(a) -> int:
    import torch

    from selfnav.evaluation.graph_fidelity import format_graph_report, graph_report

    torch.set_num_threads(a.threads)
    if a.episodes < 1:
        raise SystemExit(f"selfnav graph: --episodes must be at least 1, got {a.episodes}")
    if a.tau is not None and not 0 < a.tau < 1:
        raise SystemExit(f"selfnav graph: --tau must be in (0, 1), got {a.tau}")
    res = graph_report(a.run, episodes=a.episodes, seed=a.seed, steps=a.steps, tau=a.tau)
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


def cmd_record(a) -> int:
    from selfnav.dashboards.mcap_record import record_live
    from selfnav.protocol.transport import ZenohTransport

    print(f"recording selfnav/{a.run}/** to {a.out}; Ctrl-C to stop", file=sys.stderr)
    res = record_live(ZenohTransport(zenoh_settings(a, mode=a.zenoh_mode, connect=[a.connect])), a.run, a.out,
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


def add_commands(sub) -> None:
    """eval, graph, reproduce, dashboard, record and replay."""
    ev = sub.add_parser("eval", help="coverage, success and SPL of a trained run on an eval set")
    ev.add_argument("run", help="a run folder written by `selfnav train`")
    ev.add_argument("--eval-set", default=None, help="eval set file (default RUN/evalset.npz, made if missing)")
    ev.add_argument("--goals", type=int, default=None, help="goals when making an eval set (default by preset)")
    ev.add_argument("--random", action="store_true", help="evaluate the Random baseline on this run's house instead")
    ev.add_argument("--goal-blind", action="store_true",
                    help="navigate with the run's exploration policy, never shown the goal (a reference: how much of "
                    "the score comes from moving as the explorer does); the result goes to RUN/eval_goal_blind.json")
    ev.add_argument("--checkpoint", default=None, metavar="FILE",
                    help="evaluate this checkpoint's policies (e.g. RUN/checkpoints/curve_00020.pt) instead of the "
                    "final ones; the result goes to RUN/eval_<name>.json")
    ev.add_argument("--greedy", action="store_true",
                    help="take each policy's most likely action instead of sampling one as training does (the "
                    "paper does not say which it evaluates); the result goes to RUN/eval[...]_greedy.json")
    ev.add_argument("--wrong-goals", action="store_true",
                    help="a control: show the navigator, for each goal, the view of the goal half the eval set away, "
                    "success still measured at its own goal (how much of the score comes from the goal view); the "
                    "result goes to RUN/eval[...]_wrong_goals.json")
    ev.add_argument("--seed", type=int, default=0)
    ev.add_argument("--threads", type=at_least_one, default=2)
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
    gr.add_argument("--steps", type=at_least_one, help="steps per episode (default the run's stages.nav_explore_steps)")
    gr.add_argument("--tau", type=float, help="the SMB's insertion threshold at this evaluation only (default the "
                    "run's memory.tau): how a denser (higher) or sparser memory would map the house")
    gr.add_argument("--seed", type=int, default=0)
    gr.add_argument("--threads", type=at_least_one, default=1)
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
    rp.add_argument("--threads", type=at_least_one, default=2,
                    help="torch CPU threads of this process: SPTM, debug-mode training (default 2)")
    rp.add_argument("--eval-workers", type=at_least_one, default=None, metavar="N",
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

    rc = sub.add_parser("record", help="record a live run's wire traffic to MCAP (one channel per key)")
    rc.add_argument("--run", default="run")
    rc.add_argument("--connect", default="tcp/127.0.0.1:7447", help="learner or router endpoint")
    rc.add_argument("--zenoh-mode", choices=("peer", "client"), default="peer")
    rc.add_argument("--out", required=True, help="MCAP file")
    rc.add_argument("--seconds", type=float, default=None, help="stop after this long (default: Ctrl-C)")
    auth_args(rc)
    rc.set_defaults(fn=cmd_record)
    rp2 = sub.add_parser("replay", help="read an MCAP recording back, validating every message")
    rp2.add_argument("file")
    rp2.add_argument("--json", action="store_true")
    rp2.set_defaults(fn=cmd_replay)
