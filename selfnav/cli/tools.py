"""House and R subcommands: `selfnav house` and `selfnav rnet`."""

from __future__ import annotations

import json
import os
import sys

from selfnav.cli.common import at_least_one, cfg_args, config_of, house_args


def cmd_house_show(a) -> int:
    from selfnav.sim.show import house_show

    print(json.dumps(house_show(a.house, a.out, width=a.width, height=a.height, n_rooms=a.rooms, n_floors=a.floors,
                                n_views=a.views), indent=1))
    return 0


def cmd_rnet_train(a) -> int:
    import torch

    from selfnav.learner.rnet_job import train_job

    torch.set_num_threads(a.threads)
    cfg = config_of(a)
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


def add_commands(sub) -> None:
    """house and rnet."""
    house = sub.add_parser("house", help="generate and inspect houses").add_subparsers(dest="sub", required=True,
                                                                                        metavar="ACTION")
    show = house.add_parser("show", help="write a top-down map PNG per floor, a strip of first-person views and "
                            "the spec JSON")
    house_args(show)
    show.add_argument("--out", required=True, help="output folder")
    show.add_argument("--views", type=int, default=8, help="number of first-person views (default 8)")
    show.add_argument("--width", type=int, default=160)
    show.add_argument("--height", type=int, default=120)
    show.set_defaults(fn=cmd_house_show)

    rnet = sub.add_parser("rnet", help="stage 1: the reachability network R").add_subparsers(dest="sub",
                                                                                           required=True,
                                                                                           metavar="ACTION")
    rt = rnet.add_parser("train", help="collect random walks in one house and train R on their frame pairs")
    cfg_args(rt)
    rt.add_argument("--out", required=True, help="run folder (config, weights, checkpoints, history)")
    rt.add_argument("--seed", type=int, default=0)
    rt.add_argument("--resume", action="store_true", help="continue from the folder's last epoch checkpoint")
    rt.add_argument("--threads", type=at_least_one, default=2, help="torch CPU threads (default 2)")
    rt.add_argument("--from-mcap", nargs="+", default=None, metavar="FILE",
                    help="train on the random walks recorded in these wire recordings (`selfnav record` during stage "
                    "1) instead of walking the house; a truncated file gives what came before it")
    rt.set_defaults(fn=cmd_rnet_train)
    rv = rnet.add_parser("eval", help="accuracy and ROC AUC of R on fresh random walks (temporal and geodesic labels)")
    rv.add_argument("run", help="a folder written by `selfnav rnet train`, or a `selfnav train` run past stage 1")
    rv.add_argument("--seed", type=int, default=12345, help="seed of the fresh walks (default 12345)")
    rv.add_argument("--json", action="store_true", help="print JSON")
    rv.add_argument("--threads", type=at_least_one, default=2)
    rv.set_defaults(fn=cmd_rnet_eval)

