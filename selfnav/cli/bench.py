"""`selfnav bench`: the benchmarks, each printing ratios."""

from __future__ import annotations

import json

from selfnav.agent.config import PRESETS
from selfnav.cli.common import at_least_one


def cmd_bench_env(a) -> int:
    from selfnav.runtime.bench import bench_env

    res = bench_env(house=int(a.house) if str(a.house).isdigit() else a.house, steps=a.steps)
    if a.json:
        print(json.dumps(res, indent=1))
    else:
        for k, v in res.items():
            print(f"{k}: {v}")
    return 0


def cmd_bench_agent(a) -> int:
    from selfnav.runtime.bench import bench_agent

    res = bench_agent(presets=tuple(a.presets.split(",")), threads=a.threads)
    print(json.dumps(res, indent=1) if a.json else res)
    return 0


def cmd_bench_soak(a) -> int:
    from selfnav.runtime.soak import soak

    res = soak(preset=a.preset, house=a.house, minutes=a.minutes, actors=a.actors, sample_s=a.sample_s, out=a.out)
    print(json.dumps(res["summary"] | {"out": res["out"]}, indent=1) if a.json else
          f"{res['out']}: {json.dumps(res['summary'])}")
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


def cmd_bench_system(a) -> int:
    from selfnav.runtime.bench_system import bench_config, bench_system

    try:
        bench_config(a.preset, a.overrides)  # a bad item is named here, before any process starts
    except ValueError as e:
        raise SystemExit(f"selfnav bench system: invalid configuration: {e}")
    res = bench_system(preset=a.preset, house=a.house, window=a.window, train=not a.no_train, overrides=a.overrides)
    print(json.dumps(res, indent=1) if a.json else res)
    return 0


def add_commands(sub) -> None:
    """bench and its targets."""
    bench = sub.add_parser("bench", help="benchmarks that print ratios").add_subparsers(dest="sub", required=True,
                                                                                        metavar="TARGET")
    be = bench.add_parser("env", help="render vs step throughput at 160x120 and 64x64, and two-process speed-up")
    be.add_argument("--house", default="0", help="house seed (default 0)")
    be.add_argument("--steps", type=int, default=600, help="steps per measurement (default 600)")
    be.add_argument("--json", action="store_true", help="print JSON")
    be.set_defaults(fn=cmd_bench_env)
    ba = bench.add_parser("agent", help="actor step (g, novelty at 100/500 entries, policy), eager g's time over "
                           "the agent's optimised g, a policy step's with an eager CNN over its frozen one, and PPO "
                           "throughput")
    ba.add_argument("--presets", default="tiny,cpu,paper", help="comma-separated presets (default tiny,cpu,paper)")
    ba.add_argument("--threads", type=at_least_one, default=1, help="torch threads (an actor uses 1; default 1)")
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
                          "navigation stage steps/s over the env alone and over the env and g, weight broadcast "
                          "latency")
    bs.add_argument("--preset", default="quick", choices=PRESETS)
    bs.add_argument("--house", default="0")
    bs.add_argument("--window", type=float, default=20.0, help="seconds measured per setting (default 20)")
    bs.add_argument("--no-train", action="store_true", help="skip the exploration-stage run")
    bs.add_argument("--set", dest="overrides", action="append", default=[], metavar="SECTION.FIELD=VALUE",
                    help="override one config field everywhere the benchmark builds one, e.g. --set env.hfov_deg=120 "
                    "(repeatable)")
    bs.add_argument("--json", action="store_true")
    bs.set_defaults(fn=cmd_bench_system)
