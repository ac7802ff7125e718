"""Which machine ran a reproduction's parts, and how fast it is: the time figures mean little without it.

A house's reproduction is often split over sessions and machines (its run folders survive, or its archive does),
and the same part takes several times longer on one host than on another. Each time `reproduce` starts work on a
house it appends one record to `<house folder>/hosts.json`: when, the CPU, its logical cores, torch's CPU
capability, and a calibration, g's forward and backward passes in frames per second on one torch thread (R's
training is mostly that). The report lists the records beside the time table, so a time can be read against the
speed of the machine it was measured on. No torch at import (the calibration imports it).
"""

from __future__ import annotations

import json
import os
import platform
import time

from selfnav.storage.atomic import atomic_write_text

HOSTS = "hosts.json"
FIELDS = ("started", "cpu", "cores", "torch_cpu", "g_frames_per_s")


def cpu_model() -> str:
    """The CPU's model name (/proc/cpuinfo on Linux; platform's otherwise; 'unknown' when neither says)."""
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def calibrate_g(cfg, seconds: float = 5.0, batch: int = 64) -> float:
    """Frames per second of g's forward and backward pass (an SGD step of R's encoder) on one torch thread, on
    random views of the config's size, measured for about `seconds` after one warm-up step."""
    import torch

    from selfnav.agent.models import build_models

    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        torch.manual_seed(0)
        net = build_models(cfg)["rnet"]
        x = torch.randint(0, 256, (batch, cfg.env.height, cfg.env.width, 3), dtype=torch.uint8)

        def sgd_step():
            net.zero_grad(set_to_none=True)
            net.embed(x).square().mean().backward()

        sgd_step()
        n, t0 = 0, time.perf_counter()
        while n == 0 or time.perf_counter() - t0 < seconds:
            sgd_step()
            n += 1
        return n * batch / (time.perf_counter() - t0)
    finally:
        torch.set_num_threads(threads)


def now() -> str:
    """The local time as a record's `started` writes it."""
    return time.strftime("%Y-%m-%d %H:%M:%S")


def describe_host(cfg, seconds: float = 5.0) -> dict:
    """This machine's record (FIELDS), its calibration measured now."""
    import torch

    return {"started": now(), "cpu": cpu_model(), "cores": os.cpu_count() or 0,
            "torch_cpu": torch.backends.cpu.get_cpu_capability(),
            "g_frames_per_s": round(calibrate_g(cfg, seconds), 1)}


class HostRecorder:
    """Appends this machine's record to a house's hosts file each time work on that house starts, stamped with
    that time; the calibration is measured once per process (the first house), as the machine does not change."""

    def __init__(self, cfg, seconds: float = 5.0, clock=now):
        self.cfg, self.seconds, self.clock = cfg, seconds, clock
        self.host: dict | None = None

    def record(self, path: str) -> tuple[dict, bool]:
        """Append the record, stamped now, to the hosts file at `path`; the record, and whether it was measured
        by this call (so that the caller logs the machine once)."""
        measured = self.host is None
        if measured:
            self.host = describe_host(self.cfg, self.seconds)
        rec = {**self.host, "started": self.clock()}
        add_host(path, rec)
        return rec, measured


def load_hosts(path: str) -> list[dict]:
    """The records of a hosts file ([] when there is none); a malformed one is a ValueError naming the file."""
    if not os.path.exists(path):
        return []
    try:
        with open(path) as f:
            rows = json.load(f)
        if not isinstance(rows, list) or not all(isinstance(r, dict) and set(FIELDS) <= set(r) for r in rows):
            raise ValueError(f"expected a list of records with {', '.join(FIELDS)}")
    except ValueError as e:
        raise ValueError(f"{path}: not a hosts file ({e}); move it aside to record hosts afresh") from None
    return rows


def merge_hosts(*lists: list[dict]) -> list[dict]:
    """The records of several files as one list, each record once, in the order they started."""
    seen, out = set(), []
    for row in sorted((r for rows in lists for r in rows), key=lambda r: r["started"]):
        key = json.dumps(row, sort_keys=True)
        if key not in seen:
            seen.add(key)
            out.append(row)
    return out


def add_host(path: str, record: dict) -> list[dict]:
    """Append `record` to the hosts file at `path` (written whole, atomically); the records now there."""
    rows = merge_hosts(load_hosts(path), [record])
    atomic_write_text(path, json.dumps(rows, indent=1))
    return rows
