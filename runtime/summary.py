"""What a finished `selfnav train` reached, in a few lines a person can act on: each stage's result and time, where
the files are, and the commands that open them."""

from __future__ import annotations

import json
import os
import re

import numpy as np

_STAGE_LINE = re.compile(r"stage (\w+) -> (\w+) after (\d+) s")


def _mean_last(rows: list[dict], key: str, n: int = 5) -> float | None:
    vals = [r[key] for r in rows if isinstance(r.get(key), (int, float))][-n:]
    return float(np.mean(vals)) if vals else None


def run_summary(out: str) -> dict:
    """From a run folder's metrics.jsonl and log.txt: R's training pair accuracy, exploration coverage and SMB size
    (mean of the last 5 updates), navigation goals reached per episode, seconds per stage, env steps."""
    rows = []
    path = os.path.join(out, "metrics.jsonl")
    if os.path.exists(path):
        with open(path) as f:
            rows = [json.loads(line) for line in f if line.strip()]
    stages = {}
    for name in ("rnet", "explore", "navigate"):
        mine = [r for r in rows if r.get("stage") == name]
        if mine:
            stages[name] = {"updates": len(mine) if name != "rnet" else 0}
    if "rnet" in stages:
        last = [r for r in rows if r.get("stage") == "rnet"][-1]
        stages["rnet"]["train_pair_accuracy"] = last.get("rnet/train_accuracy")
    ex = [r for r in rows if r.get("stage") == "explore"]
    if ex:
        stages["explore"]["coverage_m2"] = _mean_last(ex, "episode/coverage_m2")
        stages["explore"]["memory_size"] = _mean_last(ex, "episode/memory_size")
    nav = [r for r in rows if r.get("stage") == "navigate"]
    if nav:
        stages["navigate"]["goals_reached"] = _mean_last(nav, "episode/goals_reached")
        stages["navigate"]["reached_within_1m"] = _mean_last(nav, "episode/reached_within_1m")
    log = os.path.join(out, "log.txt")
    if os.path.exists(log):
        with open(log) as f:
            for m in _STAGE_LINE.finditer(f.read()):
                if m.group(1) in stages:
                    stages[m.group(1)]["seconds"] = stages[m.group(1)].get("seconds", 0) + int(m.group(3))
    final = os.path.join(out, "checkpoints", "final.pt")
    return {"out": out, "env_steps": rows[-1].get("env_steps", 0) if rows else 0, "stages": stages,
            "finished": os.path.exists(final)}


def _fmt(v, spec: str) -> str:
    return "-" if v is None else format(v, spec)


def format_summary(s: dict, rc: int | None = None) -> str:
    """The summary as lines for a terminal."""
    st, out = s["stages"], s["out"]
    head = "finished" if s["finished"] else f"stopped (learner exit code {rc})" if rc else "stopped"
    lines = [f"selfnav train: {head}, {s['env_steps']} env steps, run folder {out}"]
    if "rnet" in st:
        r = st["rnet"]
        lines.append(f"  stage 1, R:        train pair accuracy {_fmt(r.get('train_pair_accuracy'), '.3f')}"
                     f"   ({_fmt(r.get('seconds'), 'd')} s)")
    if "explore" in st:
        e = st["explore"]
        lines.append(f"  stage 2, explore:  coverage {_fmt(e.get('coverage_m2'), '.1f')} m2, SMB "
                     f"{_fmt(e.get('memory_size'), '.1f')} entries per episode (last 5 updates of {e['updates']})"
                     f"   ({_fmt(e.get('seconds'), 'd')} s)")
    if "navigate" in st:
        n = st["navigate"]
        lines.append(f"  stage 3, navigate: {_fmt(n.get('goals_reached'), '.2f')} goals reached per episode by R's "
                     f"judgement, {_fmt(n.get('reached_within_1m'), '.0%')} of them truly within 1 m (last 5 "
                     f"updates of {n['updates']})   ({_fmt(n.get('seconds'), 'd')} s)")
    lines += [f"  files: {os.path.join(out, 'metrics.jsonl')}, {os.path.join(out, 'log.txt')}, "
              f"{os.path.join(out, 'checkpoints')}/",
              f"  look:  selfnav dashboard {out} --serve     (curves, map, one episode, in the Rerun web viewer)",
              f"  score: selfnav eval {out}                  (coverage, success, SPL on held-out goals)"]
    return "\n".join(lines)
