"""A Rerun recording of an evaluation (`selfnav eval RUN --rerun FILE.rrd`): for every goal, the agent's view and
the goal view at each step, its path on the map, and the result (success, shortest and walked metres) as text,
scalars and a coloured path. Entity paths as dashboards.blueprint, plus eval/goal/<k>/path (green: reached)."""

from __future__ import annotations

import rerun as rr

from selfnav.dashboards.blueprint import open_stream
from selfnav.dashboards.rerun_view import log_house


class EvalRecorder:
    """An observer of evaluation.episodes.navigation_eval that logs to a Rerun recording."""

    def __init__(self, target: str, name: str):
        self.rec = open_stream(target, f"eval-{name}")
        self.tick, self.path, self.goals_done = 0, [], 0
        self.env = self.eval_set = None
        self._goal = None  # the goal whose view and place were logged last

    def __call__(self, env, eval_set) -> "EvalRecorder":
        """Bind to the evaluation's env and eval set (the shape `evaluate(observer=...)` expects)."""
        self.env, self.eval_set = env, eval_set
        log_house(self.rec, env.unwrapped.geometry)
        return self

    def episode(self, k: int, env) -> None:
        state = env.state
        self.path = [(state.x, state.y)]
        self.rec.set_time("eval_step", sequence=self.tick)
        self.rec.log("events", rr.TextLog(f"episode {k}: exploring from the entrance"))

    def step(self, t: int, obs, env, goal: int | None, action: int | None = None) -> None:
        state = env.state
        self.tick += 1
        self.rec.set_time("eval_step", sequence=self.tick)
        self.path.append((state.x, state.y))
        self.rec.log("agent/view", rr.Image(obs))
        self.rec.log("map/path", rr.LineStrips2D([self.path], colors=[230, 60, 40], radii=0.03))
        self.rec.log("map/agent", rr.Points2D([self.path[-1]], radii=0.2, colors=[250, 220, 0]))
        if goal is not None and (t == 0 or self._goal != goal):
            self._goal = goal
            g = self.eval_set.states[goal]
            self.rec.log("agent/goal", rr.Image(self.eval_set.views[goal]))
            self.rec.log("map/goal", rr.Points2D([(g.x, g.y)], radii=0.25, colors=[200, 40, 200]))
            self.path = [(state.x, state.y)]

    def goal_done(self, record: dict, goal_state) -> None:
        k, ok = record["goal"], record["success"]
        self.goals_done += 1
        self.rec.set_time("eval_step", sequence=self.tick)
        self.rec.log(f"eval/goal/{k:03d}/path", rr.LineStrips2D([self.path], colors=[40, 170, 60] if ok else
                                                                 [200, 60, 60], radii=0.03), static=True)
        self.rec.log("eval/success", rr.Scalars(float(ok)))
        self.rec.log("eval/shortest_m", rr.Scalars(float(record["shortest_m"])))
        self.rec.log("events", rr.TextLog(
            f"goal {k}: {'reached' if ok else 'failed'} in {record['steps']} steps, shortest "
            f"{record['shortest_m']:.1f} m, walked {record['walked_m']:.1f} m", level="INFO" if ok else "WARN"))

    def close(self) -> None:
        self.rec.flush()
        self.rec.disconnect()
