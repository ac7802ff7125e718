"""The `selfnav` command line. Each subcommand has its own --help."""

from __future__ import annotations

import argparse
import json
import os
import sys


def _house_arg(p: argparse.ArgumentParser):
    p.add_argument("--seed", "--house", dest="house", default="0",
                   help="house seed (integer) or path to a HouseSpec JSON file (default 0)")
    p.add_argument("--rooms", type=int, default=None, help="rooms per floor (default: drawn from 5..8)")
    p.add_argument("--floors", type=int, default=1, choices=(1, 2), help="number of floors (default 1)")


def cmd_house_show(a) -> int:
    import numpy as np
    from PIL import Image

    from actors.env import HouseEnv
    from actors.topdown import top_down_map

    env = HouseEnv(a.house, width=a.width, height=a.height, n_rooms=a.rooms, n_floors=a.floors)
    os.makedirs(a.out, exist_ok=True)
    spec = env.spec_house
    spec.save(os.path.join(a.out, "spec.json"))
    geo = env.geometry
    rng = np.random.default_rng(spec.seed)
    obs, _ = env.reset()
    views = [obs]  # the entrance, then random navigable poses (marked on the map)
    goals = env.sample_goal_states(rng, max(0, a.views - 1))
    views += [env.render_view(state, yaw) for state, yaw in goals]
    marks = [(state.x, state.y, (240, 80, 40)) for state, _ in goals]
    cols = min(len(views), 4)
    rows = [np.concatenate(views[i:i + cols] + [np.zeros_like(views[0])] * (cols - len(views[i:i + cols])), 1)
            for i in range(0, len(views), cols)]
    Image.fromarray(np.concatenate(rows, 0)).save(os.path.join(a.out, "views.png"))
    written = ["spec.json", "views.png"]
    for fl in range(spec.n_floors):
        on_floor = [m for m, (st, _) in zip(marks, goals) if geo.floor_of(geo.height(st)) == fl]
        top_down_map(geo, fl, points=on_floor).save(
            os.path.join(a.out, f"map_floor{fl}.png"))
        written.append(f"map_floor{fl}.png")
    summary = {"seed": spec.seed, "floors": spec.n_floors, "rooms": len(spec.rooms), "solids": len(spec.solids),
               "footprint_m": spec.footprint, "navigable_m2": round(float(geo.reachable.sum()) * geo.res ** 2, 1),
               "inferred_floor_heights": geo.floor_heights(), "files": written}
    print(json.dumps(summary, indent=1))
    env.close()
    return 0


def cmd_bench_env(a) -> int:
    from deploy.bench import bench_env

    res = bench_env(house=int(a.house) if str(a.house).isdigit() else a.house, steps=a.steps)
    if a.json:
        print(json.dumps(res, indent=1))
    else:
        for k, v in res.items():
            print(f"{k}: {v}")
    return 0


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

    bench = sub.add_parser("bench", help="benchmarks that print ratios").add_subparsers(dest="sub", required=True,
                                                                                        metavar="TARGET")
    be = bench.add_parser("env", help="render vs step throughput at 160x120 and 64x64, and two-process speed-up")
    be.add_argument("--house", default="0", help="house seed (default 0)")
    be.add_argument("--steps", type=int, default=600, help="steps per measurement (default 600)")
    be.add_argument("--json", action="store_true", help="print JSON")
    be.set_defaults(fn=cmd_bench_env)
    return ap


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.fn(args) or 0
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
