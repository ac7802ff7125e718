"""Live Rerun logging from inside a training run.

TARGET is a Rerun gRPC URL (`selfnav train --dashboard` starts a viewer and passes it; or start one with `rerun
--serve-web --bind 127.0.0.1` and pass the `rerun+http://127.0.0.1:9876/proxy` URL it prints) or a path ending in
.rrd (the stream is saved there). The learner logs every numeric metric of its rows and its log lines as events;
the first actor logs the map of its house and, after each chunk, the current episode's path, SMB entries (at their
ground-truth positions, for people only), memory-graph edges, view, and during navigation the goal's view and
position. Entity paths and layout: dashboards.blueprint.
"""

from __future__ import annotations

import numpy as np
import rerun as rr

from selfnav.actors.core import MapView
from selfnav.dashboards.blueprint import open_stream
from selfnav.dashboards.rerun_view import log_house, log_row


class LiveView:
    def __init__(self, target: str, run: str, role: str):
        self.rec = open_stream(target, run)
        self.role = role
        self._house_logged = False
        self._goal_cleared = True  # map/goal holds nothing (no goal logged, or cleared since)

    def metrics(self, row: dict):
        log_row(self.rec, row)

    def event(self, text: str, level: str = "INFO"):
        """One line of the run's log (actor joined or left, stage change, checkpoint, rejected message)."""
        self.rec.log("events", rr.TextLog(text, level=level))

    def actor_map(self, view: MapView, steps_done: int):
        """The map view of one env of an actor, after a chunk."""
        if not self._house_logged:
            log_house(self.rec, view.geometry)
            self._house_logged = True
        self.rec.set_time("actor_steps", sequence=steps_done)
        if view.path:
            self.rec.log("map/path", rr.LineStrips2D([view.path], colors=[230, 60, 40], radii=0.03))
            self.rec.log("map/agent", rr.Points2D([view.path[-1]], radii=0.2, colors=[250, 220, 0]))
        if view.smb_xy:
            self.rec.log("map/smb", rr.Points2D(view.smb_xy, radii=0.15, colors=[40, 160, 80]))
            if view.edges:
                self.rec.log("map/graph", rr.LineStrips2D(view.edges, colors=[40, 120, 200], radii=0.02))
        if view.view is not None:
            self.rec.log("agent/view", rr.Image(view.view))
        if view.goal_view is not None:
            self.rec.log("agent/goal", rr.Image(view.goal_view))
        if view.goal_xy is not None:
            self.rec.log("map/goal", rr.Points2D([view.goal_xy], radii=0.25, colors=[200, 40, 200]))
        elif not self._goal_cleared:
            self.rec.log("map/goal", rr.Clear(recursive=False))
        self._goal_cleared = view.goal_xy is None

    def close(self):
        self.rec.flush()
        self.rec.disconnect()  # finalises a .rrd (its footer) or ends the gRPC stream
