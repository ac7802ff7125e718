"""The `selfnav` command line. Each subcommand has its own --help; its handler lives with its parser, by group:
`run` (train and its processes), `results` (eval, graph, reproduce, dashboard, recordings), `tools` (house, rnet,
auth) and `bench`; `common` holds the arguments they share."""

from __future__ import annotations

import argparse
import sys

from selfnav.cli import bench, results, run, tools
from selfnav.cli.common import devices_of


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="selfnav", description="Self-supervised visual navigation in generated "
                                 "PyBullet houses (Mezghani et al.): houses, training, evaluation, benchmarks.")
    sub = ap.add_subparsers(dest="cmd", required=True, metavar="COMMAND")
    for group in (tools, run, results, bench):
        group.add_commands(sub)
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
            devices_of(args)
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
