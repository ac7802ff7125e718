"""How this package starts another process of itself: `python -P -m selfnav ...` on the code this process runs.

A plain `python -m selfnav` puts the working directory first on the child's `sys.path`, so a child started from a
git checkout imports that checkout's `selfnav`, not the one its parent imported (a frozen worktree on `PYTHONPATH`,
an installed wheel). `-P` drops that entry, and the parent's package root goes first on `PYTHONPATH`. Also: how a
benchmark collects the results of the multiprocessing children it spawned (`gather`)."""

from __future__ import annotations

import os
import queue
import sys
import time
from pathlib import Path

import selfnav


def package_root() -> str:
    """The folder that holds the `selfnav` package this process imported."""
    return str(Path(selfnav.__file__).resolve().parent.parent)


def selfnav_argv(*args: str) -> list[str]:
    """The command line of `selfnav ARGS...` in a child process (pass `env=selfnav_env()` beside it)."""
    return [sys.executable, "-P", "-m", "selfnav", *args]


def selfnav_env(base: dict[str, str] | None = None) -> dict[str, str]:
    """`base` (default: this process's environment) with this process's package root first on `PYTHONPATH`."""
    env, root = dict(os.environ if base is None else base), package_root()
    rest = [p for p in env.get("PYTHONPATH", "").split(os.pathsep) if p and p != root]
    env["PYTHONPATH"] = os.pathsep.join([root, *rest])
    return env


def gather(procs, results, what: str, timeout: float = 600.0) -> list:
    """One result from each of `procs` (multiprocessing processes, started) off the queue `results`, in arrival order.
    A child that exits with an error, or results still missing after `timeout` s, terminates them all and raises a
    RuntimeError naming `what`, the count that reported and the exit codes: no wait on a child that is dead."""
    got, deadline = [], time.monotonic() + timeout
    while len(got) < len(procs):
        try:
            got.append(results.get(timeout=1.0))
        except queue.Empty:
            dead = [p.exitcode for p in procs if p.exitcode not in (None, 0)]
            if dead or time.monotonic() > deadline:
                for p in procs:
                    p.terminate()
                    p.join(10)
                raise RuntimeError(f"{what}: {len(got)} of {len(procs)} loop processes reported"
                                   + (f"; exit codes {dead}" if dead else f" within {timeout:g} s"))
    return got
