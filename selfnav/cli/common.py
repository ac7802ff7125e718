"""What the `selfnav` subcommands share: config, device, Zenoh and init arguments, read the same way by each."""

from __future__ import annotations

import argparse
import os

from selfnav.agent.config import PRESETS  # config is plain dataclasses: cheap to import for --help


def house_args(p: argparse.ArgumentParser):
    p.add_argument("--seed", "--house", dest="house", default="0",
                   help="house seed (integer) or path to a HouseSpec JSON file (default 0)")
    p.add_argument("--rooms", type=int, default=None, help="rooms per floor (default: drawn from 5..8)")
    p.add_argument("--floors", type=int, default=1, choices=(1, 2), help="number of floors (default 1)")


def at_least_one(text: str) -> int:
    """argparse type of a count such as torch threads: a whole number >= 1."""
    try:
        n = int(text)
    except ValueError:
        n = 0
    if n < 1:
        raise argparse.ArgumentTypeError(f"must be a whole number of at least 1, got {text!r}")
    return n


def cfg_args(p: argparse.ArgumentParser):
    p.add_argument("--preset", default="cpu", choices=PRESETS, help="config preset (default cpu)")
    p.add_argument("--house", default="0", help="house seed or spec JSON path (default 0)")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="SECTION.FIELD=VALUE",
                   help="override one config field, e.g. --set stages.explore_updates=5 (repeatable; the environment "
                   "variable SELFNAV_SET holds more, space-separated, applied first)")


SET_ENV = "SELFNAV_SET"
"""Overrides from the environment, space-separated SECTION.FIELD=VALUE items applied before --set: for launches
whose command lines are fixed (compose's SET in deploy/.env)."""


def config_of(a):
    import shlex

    from selfnav.agent.config import apply_overrides, preset

    try:
        return apply_overrides(preset(a.preset), shlex.split(os.environ.get(SET_ENV, "")) + a.overrides)
    except ValueError as e:
        raise SystemExit(f"invalid configuration: {e}")


def cfg_argv(a) -> list[str]:
    out = ["--preset", a.preset, "--house", str(a.house)]
    for o in a.overrides:
        out += ["--set", o]
    return out


def init_of(a):
    if not a.init_from:
        return None
    if not os.path.exists(a.init_from):
        raise SystemExit(f"--init-from {a.init_from}: no such checkpoint")
    return (a.init_from, a.init_stage)


def rerun_arg(p):
    p.add_argument("--rerun", default=None, metavar="TARGET",
                   help="live Rerun logging: a rerun+http:// URL of a viewer (e.g. from `rerun --serve-web --bind "
                   "127.0.0.1`), or a .rrd file (debug mode)")


def device_arg(p, default: str, what: str, flag: str = "--device"):
    p.add_argument(flag, default=default, metavar="DEVICE",
                   help=f"where {what} runs: auto (CUDA when torch sees a GPU, else the CPU), cpu, cuda or cuda:N "
                   f"(default {default})")


def devices_of(a) -> tuple:
    """The torch devices of --device (and --actor-device), checked before anything starts."""
    from selfnav.agent.device import resolve_device

    return tuple(resolve_device(getattr(a, k), "--" + k.replace("_", "-")) for k in ("device", "actor_device")
                 if hasattr(a, k))


def auth_args(p, train: bool = False):
    extra = (" (default: a fresh secret in RUN/auth.txt for the processes this command starts)" if train else
             " (default: none; give every process of a run the same file)")
    p.add_argument("--auth", default=None, metavar="FILE",
                   help="Zenoh user/password authentication: FILE holds user:password lines; this process presents "
                   "the first and admits only peers that present one of them" + extra)
    p.add_argument("--zenoh-config", default=None, metavar="FILE",
                   help="a JSON object of further zenoh config entries, key path -> value, e.g. "
                   '{"transport/link/tls/root_ca_certificate": "ca.pem"} with tls/ endpoints (deploy/README.md)')


def zenoh_settings(a, **kw):
    """The ZenohSettings of a process: kw (mode, listen, connect) plus its --auth and --zenoh-config files."""
    from selfnav.protocol.transport import ZenohSettings, read_zenoh_extra

    extra = read_zenoh_extra(a.zenoh_config) if a.zenoh_config else {}
    return ZenohSettings(**kw, auth_file=a.auth, extra_json5=extra)


def init_args(p):
    p.add_argument("--init-from", default=None, metavar="CHECKPOINT",
                   help="start from another run's checkpoint (its R, and its exploration policy for navigate)")
    p.add_argument("--init-stage", default="navigate", choices=("explore", "navigate"),
                   help="the stage to start at with --init-from (default navigate)")


def actor_seed_arg(text: str) -> int:
    """--seed of an actor: an integer, or 'auto' for a fresh one from the OS (replicas started alike, e.g. by
    compose, then walk apart, and so does a restarted container)."""
    if text == "auto":
        return int.from_bytes(os.urandom(4), "little") & 0x7FFFFFFF
    try:
        return int(text)
    except ValueError:
        raise SystemExit(f"--seed must be an integer or 'auto', got {text!r}") from None
