"""selfnav/House-v0: first-person RGB navigation in a generated PyBullet house, with no reward.

Observations are RGB only. Ground truth (pose, floor, room, collisions) is in `info` and in the env's methods for
metrics and dashboards, never in the observation. The reward is always 0: every learning signal in selfnav is
intrinsic and computed by the agent.
"""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np

from selfnav.agent.config import Config
from selfnav.sim.geometry import AGENT_RADIUS, AgentState, HouseGeometry
from selfnav.sim.housegen import generate_house
from selfnav.sim.houses import HouseSpec
from selfnav.sim.world import World

FORWARD, TURN_LEFT, TURN_RIGHT = 0, 1, 2
ACTION_NAMES = ("forward", "turn_left", "turn_right")


def resolve_house(house, **gen_kwargs) -> HouseSpec:
    """A HouseSpec from a seed (int or digit string), a spec, or a path to a spec JSON file."""
    if isinstance(house, HouseSpec):
        return house
    if isinstance(house, (int, np.integer)) and not isinstance(house, bool):
        return generate_house(int(house), **gen_kwargs)
    if isinstance(house, str):
        if house.lstrip("-").isdigit():
            return generate_house(int(house), **gen_kwargs)
        return HouseSpec.load(house)
    raise TypeError(f"house must be a seed, a HouseSpec or a path to a spec file, got {type(house).__name__}")


class HouseEnv(gym.Env):
    """The agent moves `forward_step` metres or turns `turn_deg` degrees per action; episodes start at the
    entrance (the spec's start pose) and are truncated after `max_steps`."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(self, house=0, width: int = 160, height: int = 120, forward_step: float = 1.0,
                 turn_deg: float = 45.0, max_steps: int = 1000, renderer: str = "tiny", hfov_deg: float = 90.0,
                 render_mode: str | None = None, n_rooms: int | None = None, n_floors: int = 1):
        gen = {"n_rooms": n_rooms, "n_floors": n_floors}
        self.spec_house = resolve_house(house, **gen)
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        if forward_step <= 0 or turn_deg <= 0 or max_steps < 1:
            raise ValueError("forward_step and turn_deg must be positive and max_steps at least 1")
        self.render_mode = render_mode
        self.forward_step = float(forward_step)
        self.turn = math.radians(turn_deg)
        self.max_steps = int(max_steps)
        self.geometry = HouseGeometry(self.spec_house, radius=AGENT_RADIUS)
        self.world = World(self.spec_house, width, height, hfov_deg=hfov_deg, renderer=renderer)
        self.observation_space = gym.spaces.Box(0, 255, (height, width, 3), np.uint8)
        self.action_space = gym.spaces.Discrete(3)
        s = self.spec_house.start
        self._start = (AgentState(s.x, s.y, self.geometry.floor_layer(s.floor)), s.yaw)
        self.state, self.yaw = self._start
        self.t = 0
        self._obs = None

    # gymnasium API
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        self.state, self.yaw = self._start
        if options and "pose" in options:  # start elsewhere (evaluation tools): (x, y, layer, yaw)
            x, y, layer, yaw = options["pose"]
            self.state, self.yaw = AgentState(float(x), float(y), int(layer)), float(yaw)
        self.t = 0
        self._obs = self._render_obs()
        return self._obs, self._info(False)

    def respawn(self) -> tuple[np.ndarray, dict]:
        """Back to the entrance within the episode (its step count runs on): the view and info there."""
        if self._obs is None:
            raise RuntimeError("respawn() called before reset()")
        self.state, self.yaw = self._start
        self._obs = self._render_obs()
        return self._obs, self._info(False)

    def step(self, action):
        if not self.action_space.contains(action):
            raise ValueError(f"invalid action {action!r}: expected an integer in 0..2 "
                             f"({', '.join(f'{i}={n}' for i, n in enumerate(ACTION_NAMES))})")
        if self._obs is None:
            raise RuntimeError("step() called before reset()")
        a = int(action)
        collided = False
        if a == FORWARD:
            self.state, collided = self.geometry.move(self.state, self.forward_step * math.cos(self.yaw),
                                                      self.forward_step * math.sin(self.yaw))
        else:
            self.yaw = _wrap(self.yaw + (self.turn if a == TURN_LEFT else -self.turn))
        self.t += 1
        self._obs = self._render_obs()
        return self._obs, 0.0, False, self.t >= self.max_steps, self._info(collided)

    def render(self):
        if self.render_mode == "rgb_array":
            return self._obs.copy() if self._obs is not None else self._render_obs()
        return None

    def close(self):
        self.world.close()

    # ground truth, for metrics and dashboards
    def _render_obs(self):
        return self.world.render(self.state.x, self.state.y, self.geometry.height(self.state), self.yaw)

    def _info(self, collided: bool) -> dict:
        z = self.geometry.height(self.state)
        return {"pose": np.array([self.state.x, self.state.y, z, self.yaw]), "layer": self.state.layer,
                "floor": self.geometry.floor_of(z), "room": self.geometry.room_of(self.state), "collided": collided,
                "t": self.t}

    @property
    def pose(self) -> tuple[float, float, float, float]:
        return self.state.x, self.state.y, self.geometry.height(self.state), self.yaw

    def render_view(self, state: AgentState, yaw: float) -> np.ndarray:
        """The RGB view at any body position (for image goals)."""
        return self.world.render(state.x, state.y, self.geometry.height(state), yaw)

    def sample_goal_states(self, rng: np.random.Generator, n: int) -> list[tuple[AgentState, float]]:
        """n random navigable positions, each with a random heading."""
        return [(s, float(rng.uniform(-math.pi, math.pi))) for s in self.geometry.sample_states(rng, n)]

    def geodesic_to(self, goal: AgentState) -> float:
        return self.geometry.geodesic(self.state, goal)


def _wrap(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi


def make_env(house, cfg: Config, max_steps: int):
    """`selfnav/House-v0` at the config's env settings (view size, step, turn, rooms, floors)."""
    e = cfg.env
    return gym.make("selfnav/House-v0", house=house, width=e.width, height=e.height, forward_step=e.forward_step,
                    turn_deg=e.turn_deg, max_steps=max_steps, n_rooms=e.n_rooms, n_floors=e.n_floors,
                    renderer=e.renderer, hfov_deg=e.hfov_deg)
