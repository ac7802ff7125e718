"""Live Rerun logging from inside a training run.

TARGET is a Rerun gRPC URL (start a viewer with `rerun --serve-web --bind 127.0.0.1` and pass the
`rerun+http://127.0.0.1:9876/proxy` URL it prints) or a path ending in .rrd (the stream is saved there). The learner
logs every metrics row; the first actor logs the map of its house and, after each chunk, the current episode's
path, SMB entries (at their ground-truth positions, for people only), memory-graph edges and view.
"""

from __future__ import annotations

import numpy as np
import rerun as rr

from selfnav.actors.core import MapView
from selfnav.dashboards.rerun_view import SCALARS, log_house


class LiveView:
    def __init__(self, target: str, run: str, role: str):
        self.rec = rr.RecordingStream("selfnav", recording_id=run)
        if target.endswith(".rrd"):
            self.rec.save(target)
        elif target.startswith("rerun"):
            self.rec.connect_grpc(target)
        else:
            raise ValueError(f"--rerun {target!r}: give a rerun+http:// URL or a .rrd path")
        self.role = role
        self._house_logged = False

    def metrics(self, row: dict):
        self.rec.set_time("update", sequence=int(row.get("update", 0)))
        self.rec.set_time("env_steps", sequence=int(row.get("env_steps", 0)))
        for k in SCALARS:
            v = row.get(k)
            if isinstance(v, (int, float)) and np.isfinite(v):
                self.rec.log(f"training/{row['stage']}/{k}", rr.Scalars(float(v)))

    def actor_map(self, view: MapView, steps_done: int):
        """The map view of one env of an actor, after a chunk."""
        if not self._house_logged:
            log_house(self.rec, view.geometry)
            self._house_logged = True
        self.rec.set_time("actor_steps", sequence=steps_done)
        if view.path:
            self.rec.log(f"map/{self.role}/path", rr.LineStrips2D([view.path], colors=[230, 60, 40], radii=0.03))
            self.rec.log(f"map/{self.role}/agent", rr.Points2D([view.path[-1]], radii=0.2, colors=[250, 220, 0]))
        if view.smb_xy:
            self.rec.log(f"map/{self.role}/smb", rr.Points2D(view.smb_xy, radii=0.15, colors=[40, 160, 80]))
            if view.edges:
                self.rec.log(f"map/{self.role}/graph", rr.LineStrips2D(view.edges, colors=[40, 120, 200], radii=0.02))
        if view.view is not None:
            self.rec.log(f"{self.role}/view", rr.Image(view.view))

    def close(self):
        self.rec.flush()
        self.rec.disconnect()  # finalises a .rrd (its footer) or ends the gRPC stream
