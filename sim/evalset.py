"""Eval sets: random navigable goal locations of one house, each with its RGB view and pose, saved to a file so that
every method and run is evaluated on the same goals."""

from __future__ import annotations

import json
from dataclasses import dataclass, replace

import numpy as np

from selfnav.sim.geometry import AgentState
from selfnav.storage.atomic import atomic_write

FORMAT = "selfnav.evalset/1"


@dataclass
class EvalSet:
    house: str
    views: np.ndarray  # [N, H, W, 3] uint8
    states: list[AgentState]
    yaws: np.ndarray  # [N]
    start_distance: np.ndarray  # [N] geodesic from the entrance (m)
    hfov_deg: float = 90.0  # the camera's horizontal field of view the views were rendered at (files before it: 90)

    def __len__(self):
        return len(self.states)

    def head(self, n: int) -> "EvalSet":
        """The first n goals (a small fixed evaluation, e.g. for learning curves)."""
        return replace(self, views=self.views[:n], states=self.states[:n], yaws=self.yaws[:n],
                       start_distance=self.start_distance[:n])

    def with_wrong_views(self) -> "EvalSet":
        """The wrong-goal control's set (`eval --wrong-goals`): goal g keeps its state, heading and distance, with
        the view of goal (g + N // 2) mod N, so an agent is shown another goal while it is scored at its own."""
        if len(self) < 2:
            raise ValueError(f"wrong goals need an eval set of at least 2 goals, not {len(self)}")
        return replace(self, views=np.roll(self.views, -(len(self) // 2), axis=0))

    def save(self, path: str):
        arr = np.array([[s.x, s.y, s.layer] for s in self.states], float)
        meta = np.array(json.dumps({"format": FORMAT, "house": self.house, "hfov_deg": self.hfov_deg}))
        atomic_write(path, "wb", lambda f: np.savez_compressed(f, views=self.views, states=arr, yaws=self.yaws,
                                                               start_distance=self.start_distance, meta=meta))

    @staticmethod
    def load(path: str) -> "EvalSet":
        try:
            z = np.load(path, allow_pickle=False)
            meta = json.loads(str(z["meta"]))
            views, states, yaws, dist = z["views"], z["states"], z["yaws"], z["start_distance"]
        except Exception as e:  # a truncated or foreign file
            raise ValueError(f"{path}: not a selfnav eval set ({e})") from None
        if meta.get("format") != FORMAT:
            raise ValueError(f"{path}: format {meta.get('format')!r}, expected {FORMAT!r}")
        n = len(states)
        if views.dtype != np.uint8 or views.ndim != 4 or len(views) != n or len(yaws) != n or len(dist) != n:
            raise ValueError(f"{path}: inconsistent arrays (views {views.shape}, states {states.shape})")
        return EvalSet(meta["house"], views, [AgentState(float(x), float(y), int(l)) for x, y, l in states], yaws,
                       dist, float(meta.get("hfov_deg", 90.0)))


def make_eval_set(env, house, n: int, seed: int = 2020) -> EvalSet:
    """n random reachable goal positions with random headings; views rendered at the env's resolution."""
    base = env.unwrapped
    rng = np.random.default_rng(seed)
    geo = base.geometry
    start = base._start[0]
    goals = base.sample_goal_states(rng, n)
    views = np.stack([base.render_view(s, yaw) for s, yaw in goals])
    dist = np.array([geo.geodesic(start, s) for s, _ in goals])
    return EvalSet(str(house), views, [s for s, _ in goals], np.array([y for _, y in goals]), dist,
                   base.world.hfov_deg)
