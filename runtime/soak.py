"""`selfnav bench soak`: a training run held for M minutes, sampled every few seconds: the resident memory of every
process (learner, actors, launcher), the env steps/s, and what was dropped or rejected and why.

The summary gives each process's memory growth after warm-up (the first `warmup_frac` of the samples): a process
that leaks grows steadily; a healthy one levels off. Writes soak.json (samples and summary) and soak.png.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import tempfile
import time

from selfnav.runtime.child import selfnav_argv, selfnav_env
from selfnav.storage.progress import progress_bar


def _rss_mb(pid: int) -> float | None:
    try:
        for line in open(f"/proc/{pid}/status"):
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024
    except OSError:
        return None
    return None


def _processes(run: str) -> dict[str, int]:
    """role -> pid of the run's learner and actors (found by their command lines)."""
    out = subprocess.run(["pgrep", "-af", "--", f"--run {run}"], capture_output=True, text=True).stdout
    procs = {}
    for line in out.splitlines():
        pid, _, cmd = line.partition(" ")
        args = cmd.split()
        if "learner" in args:
            procs["learner"] = int(pid)
        elif "actor" in args and "--id" in args:
            procs[f"actor {args[args.index('--id') + 1]}"] = int(pid)
    return procs


def _last_row(path: str) -> dict | None:
    try:
        with open(path, "rb") as f:
            lines = f.read().splitlines()
        return json.loads(lines[-1]) if lines else None
    except (OSError, ValueError):
        return None


def soak(preset: str = "quick", house: str = "0", minutes: float = 30.0, actors: int = 2, sample_s: float = 10.0,
         out: str | None = None, warmup_frac: float = 0.2, progress: bool = True) -> dict:
    out = out or tempfile.mkdtemp(prefix="soak-")
    os.makedirs(out, exist_ok=True)
    run = f"soak{os.getpid()}"
    folder = os.path.join(out, "run")
    cmd = selfnav_argv("train", "--preset", preset, "--house", house, "--out", folder, "--run", run, "--actors",
                       str(actors), "--no-progress", "--set", "stages.explore_updates=100000000")
    launcher = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=selfnav_env())
    samples, t0 = [], time.monotonic()
    metrics = os.path.join(folder, "metrics.jsonl")
    try:
        with progress_bar(total=int(minutes * 60), desc="soak", unit="s", disable=not progress) as bar:
            while time.monotonic() - t0 < minutes * 60 and launcher.poll() is None:
                time.sleep(sample_s)
                row = _last_row(metrics) or {}
                rss = {role: _rss_mb(pid) for role, pid in _processes(run).items()}
                rss["launcher"] = _rss_mb(launcher.pid)
                samples.append({"t_s": round(time.monotonic() - t0, 1), "rss_mb": rss,
                                "env_steps": row.get("env_steps"), "stage": row.get("stage"),
                                "update": row.get("update"),
                                "dropped": {k: v for k, v in row.items() if k.startswith(("rejected/", "dropped/"))}})
                bar.n = min(int(time.monotonic() - t0), bar.total)
                bar.refresh()
    finally:
        if launcher.poll() is None:
            launcher.send_signal(signal.SIGTERM)
            try:
                launcher.wait(timeout=60)
            except subprocess.TimeoutExpired:
                launcher.kill()
    res = {"preset": preset, "house": house, "minutes": minutes, "actors": actors, "sample_s": sample_s,
           "samples": samples, "summary": summarise(samples, warmup_frac)}
    with open(os.path.join(out, "soak.json"), "w") as f:
        json.dump(res, f, indent=1)
    plot(res, os.path.join(out, "soak.png"))
    res["out"] = out
    return res


def summarise(samples: list[dict], warmup_frac: float = 0.2) -> dict:
    """Per process: resident memory at the end of warm-up and at the end, and the growth between them; the env
    steps/s after warm-up; the last drop and rejection counts."""
    if len(samples) < 3:
        return {"error": f"only {len(samples)} samples: run longer"}
    # warm-up: the first warmup_frac of the time, and until the policy stages (stage 1 holds walks, then R trains)
    t_end = samples[-1]["t_s"]
    w = next((i for i, s in enumerate(samples) if s["t_s"] >= warmup_frac * t_end and s["stage"] in
              ("explore", "navigate")), None)
    if w is None or w >= len(samples) - 1:
        return {"error": "the run never got past warm-up and stage 1: run longer"}
    after = samples[w:]
    procs = {}
    for role in sorted({r for s in samples for r in s["rss_mb"]}):
        vals = [s["rss_mb"].get(role) for s in after if s["rss_mb"].get(role) is not None]
        if len(vals) >= 2:
            procs[role] = {"rss_mb_after_warmup": round(vals[0], 1), "rss_mb_end": round(vals[-1], 1),
                           "rss_mb_max": round(max(vals), 1),
                           "growth_pct": round(100 * (vals[-1] - vals[0]) / vals[0], 1)}
    steps = [(s["t_s"], s["env_steps"]) for s in after if s["env_steps"] is not None]
    sps = (steps[-1][1] - steps[0][1]) / (steps[-1][0] - steps[0][0]) if len(steps) >= 2 and \
        steps[-1][0] > steps[0][0] else None
    return {"processes": procs, "env_steps_per_s_after_warmup": None if sps is None else round(sps, 1),
            "max_growth_pct": max((p["growth_pct"] for p in procs.values()), default=None),
            "dropped": samples[-1]["dropped"], "warmup_s": samples[w]["t_s"]}


def plot(res: dict, path: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    samples = res["samples"]
    if not samples:
        return
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4))
    t = [s["t_s"] / 60 for s in samples]
    for role in sorted({r for s in samples for r in s["rss_mb"]}):
        a.plot(t, [s["rss_mb"].get(role) for s in samples], label=role)
    a.set_xlabel("minutes")
    a.set_ylabel("resident memory (MB)")
    a.legend(fontsize=8)
    steps = [(s["t_s"], s["env_steps"]) for s in samples if s["env_steps"] is not None]
    if len(steps) > 1:
        b.plot([x[0] / 60 for x in steps[1:]], [(y1 - y0) / max(x1 - x0, 1e-9) for (x0, y0), (x1, y1) in
                                                zip(steps, steps[1:])])
    b.set_xlabel("minutes")
    b.set_ylabel("env steps/s (between samples)")
    fig.suptitle(f"soak: {res['preset']} preset, {res['actors']} actors, {res['minutes']:g} min")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
