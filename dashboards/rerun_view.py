"""Rerun views of a run: training curves, and the maps of one episode of the trained agent (its path, the SMB
entries where they were inserted, the memory graph's edges, what it saw).

World-frame entities (`map/...`) are in metres. SMB positions are ground truth recorded beside the agent, for people
to look at; the agent itself never sees them.
"""

from __future__ import annotations

import json
import os

import numpy as np
import rerun as rr

from selfnav.dashboards.blueprint import APP_ID, blueprint
from selfnav.evaluation.agents import PolicyAgent, run_house
from selfnav.evaluation.run_eval import eval_env

SKIP = ("time", "update", "version", "env_steps", "stage")
"""Row fields that are not curves (the timelines, and the stage in the path)."""


def log_row(rec: rr.RecordingStream, row: dict, index: int | None = None) -> int:
    """Every finite number of one metrics row as a scalar under training/<stage>/<key>, on the `update` and
    `env_steps` timelines. Returns how many were logged."""
    rec.set_time("update", sequence=int(row.get("update", 0) if index is None else index))
    rec.set_time("env_steps", sequence=int(row.get("env_steps", 0)))
    n = 0
    for k, v in row.items():
        if k in SKIP or isinstance(v, bool) or not isinstance(v, (int, float)) or not np.isfinite(v):
            continue
        rec.log(f"training/{row.get('stage', 'unknown')}/{k}", rr.Scalars(float(v)))
        n += 1
    return n


def log_metrics(rec: rr.RecordingStream, metrics_path: str) -> int:
    n = 0
    with open(metrics_path) as f:
        for line in f:
            if line.strip():
                log_row(rec, json.loads(line))
                n += 1
    return n


def log_house(rec: rr.RecordingStream, geo, floor: int = 0):
    """Walls and furniture footprints as line strips, the navigable grid as points, on the map."""
    spec = geo.spec
    z0, z1 = spec.floor_z(floor), spec.floor_z(floor) + spec.wall_height
    walls, furniture = [], []
    for s in spec.solids:
        if not (s.lo[2] < z1 and s.hi[2] > z0) or not s.collides:
            continue
        x0, y0, x1, y1 = s.lo[0], s.lo[1], s.hi[0], s.hi[1]
        (walls if s.kind == "wall" else furniture).append([[x0, y0], [x1, y0], [x1, y1], [x0, y1], [x0, y0]])
    rec.log("map/walls", rr.LineStrips2D(walls, colors=[30, 30, 30]), static=True)
    rec.log("map/furniture", rr.LineStrips2D(furniture, colors=[80, 110, 170]), static=True)
    ii, jj = np.nonzero(geo.reachable[geo.floor_layer(floor)][::3, ::3])
    pts = np.stack([geo.origin[0] + (ii * 3 + 0.5) * geo.res, geo.origin[1] + (jj * 3 + 0.5) * geo.res], 1)
    rec.log("map/navigable", rr.Points2D(pts, radii=0.05, colors=[200, 200, 200]), static=True)


def log_episode(rec: rr.RecordingStream, env, agent, steps: int, seed: int = 0):
    """Run one exploration episode of `agent`, logging view, path, SMB entries and graph edges at every step."""
    base = env.unwrapped
    obs, _ = env.reset(seed=seed)
    agent.reset()
    path, mem_xy = [], []
    for t in range(steps):
        rec.set_time("step", sequence=t)
        action = agent.act(obs, t)
        memory = getattr(agent, "memory", None)
        if memory is not None and memory.size > len(mem_xy):
            mem_xy.append((base.state.x, base.state.y))
        path.append((base.state.x, base.state.y))
        rec.log("agent/view", rr.Image(obs))
        rec.log("map/path", rr.LineStrips2D([path], colors=[230, 60, 40], radii=0.03))
        rec.log("map/agent", rr.Points2D([path[-1]], radii=0.2, colors=[250, 220, 0]))
        if mem_xy:
            rec.log("map/smb", rr.Points2D(mem_xy, radii=0.15, colors=[40, 160, 80],
                                           labels=[str(i) for i in range(len(mem_xy))]))
            edges = [[mem_xy[a], mem_xy[b]] for a, b in memory.graph.edges() if a < len(mem_xy) and b < len(mem_xy)]
            if edges:
                rec.log("map/graph", rr.LineStrips2D(edges, colors=[40, 120, 200], radii=0.02))
        obs, *_ = env.step(action)
    return {"steps": steps, "smb_entries": len(mem_xy)}


def record_run(run: str, out_rrd: str | None = None, steps: int | None = None, serve: bool = False) -> dict:
    """A recording of a run folder: its metrics, and one episode of its trained exploration policy."""
    rec = rr.RecordingStream(APP_ID, recording_id=os.path.basename(os.path.abspath(run)))
    rec.send_blueprint(blueprint())
    if serve:
        url = rec.serve_grpc()
        rr.serve_web_viewer(connect_to=url)
    if out_rrd:
        rec.save(out_rrd)
    n = log_metrics(rec, os.path.join(run, "metrics.jsonl"))
    agent = PolicyAgent.from_run(run)
    env = eval_env(run_house(run), agent.cfg)
    log_house(rec, env.unwrapped.geometry)
    ep = log_episode(rec, env, agent, steps or agent.cfg.stages.nav_explore_steps)
    env.close()
    rec.flush()
    if not serve:
        rec.disconnect()  # finalise the .rrd
    return {"metrics_rows": n, **ep, "rrd": out_rrd}
