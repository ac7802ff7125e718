"""The Rerun layout that opens ready to read: the map beside the first-person view and the goal, time series
grouped by stage, and a log of events. Sent with every live stream and recording; `selfnav dashboard` also writes
it as a .rbl file.

Entity paths (the same live and in recordings):
    map/walls, map/furniture, map/navigable     the house (static, metres)
    map/path, map/agent, map/smb, map/graph     the first actor's episode: path, position, SMB entries, graph edges
    map/goal                                    the current navigation goal's position
    agent/view, agent/goal                      what the agent sees, and its goal view
    training/<stage>/<metric>                   every numeric metric of the learner's rows (e.g. reward/curiosity)
    events                                      text: actors joining and leaving, stage changes, checkpoints,
                                                rejected messages with their reasons
"""

from __future__ import annotations

import rerun as rr
import rerun.blueprint as rrb

APP_ID = "selfnav"


def _series(name: str, *paths: str) -> rrb.TimeSeriesView:
    return rrb.TimeSeriesView(name=name, contents=[f"+ {p}" for p in paths])


def blueprint() -> rrb.Blueprint:
    explore = rrb.Vertical(
        _series("rewards by source", "/training/explore/reward/**"),
        _series("coverage (m2), SMB size", "/training/explore/episode/coverage_m2",
                "/training/explore/episode/memory_size"),
        _series("losses, KL", "/training/explore/losses/**"), name="explore")
    navigate = rrb.Vertical(
        _series("rewards by source", "/training/navigate/reward/**"),
        _series("goals reached per episode", "/training/navigate/episode/goals_reached",
                "/training/navigate/episode/oracle_goals_reached", "/training/navigate/episode/reached_within_1m"),
        _series("losses, KL", "/training/navigate/losses/**"), name="navigate")
    system = rrb.Vertical(
        _series("steps/s", "/training/explore/charts/SPS", "/training/navigate/charts/SPS",
                "/training/explore/actors/**", "/training/navigate/actors/**"),
        _series("policy lag (versions behind, mean per batch) and stale steps", "/training/explore/policy_lag",
                "/training/navigate/policy_lag", "/training/explore/stale_steps", "/training/navigate/stale_steps"),
        _series("rejected, dropped, evicted messages", "/training/explore/rejected/**",
                "/training/navigate/rejected/**", "/training/explore/dropped/**", "/training/navigate/dropped/**"),
        name="system")
    stage1 = rrb.Vertical(_series("R: loss, train pair accuracy", "/training/rnet/**"), name="R")
    left = rrb.Vertical(
        rrb.Spatial2DView(name="map", origin="/map"),
        rrb.Horizontal(rrb.Spatial2DView(name="view", origin="/agent/view"),
                       rrb.Spatial2DView(name="goal", origin="/agent/goal")),
        row_shares=[3, 1])
    right = rrb.Vertical(rrb.Tabs(explore, navigate, system, stage1), rrb.TextLogView(name="events",
                                                                                       origin="/events"),
                         row_shares=[3, 1])
    return rrb.Blueprint(rrb.Horizontal(left, right, column_shares=[1, 1]), collapse_panels=True)


def open_stream(target: str, recording_id: str) -> rr.RecordingStream:
    """A recording that streams to `target` (a rerun+http:// viewer URL) or saves to it (a .rrd path), with the
    layout sent first. Raises ValueError for anything else."""
    rec = rr.RecordingStream(APP_ID, recording_id=recording_id)
    if target.endswith(".rrd"):
        rec.save(target)
    elif target.startswith("rerun"):
        rec.connect_grpc(target)
    else:
        raise ValueError(f"--rerun {target!r}: give a rerun+http:// URL or a .rrd path")
    rec.send_blueprint(blueprint())
    return rec


def save_blueprint(path: str) -> str:
    """Write the layout as a .rbl file (`rerun FILE.rbl` opens it beside a recording)."""
    blueprint().save(APP_ID, path)
    return path
