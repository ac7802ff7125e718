"""One view of house 2 at the pose where session 53's 120-degree explorer stalled (x 5.8, y 4.9, facing -x), and
the same pose 1 cm along x, timed: HFOV degrees, the projection's near plane NEAR metres.

    python docs/results/fov_h2/render_pose.py HFOV NEAR
"""
import math
import sys
import time

import pybullet as p

from selfnav.agent.config import preset
from selfnav.sim.env import make_env
from selfnav.sim.geometry import AgentState

fov, near = float(sys.argv[1]), float(sys.argv[2])
cfg = preset("cpu")
cfg.env.hfov_deg = fov
e = make_env(2, cfg, 10).unwrapped
w = e.world
vfov = 2 * math.degrees(math.atan(math.tan(math.radians(fov) / 2) * w.height / w.width))
w._proj = p.computeProjectionMatrixFOV(vfov, w.width / w.height, near, 40.0, physicsClientId=w.client)
for dx in (0.0, 0.01):
    t = time.perf_counter()
    e.render_view(AgentState(5.8 + dx, 4.9, 0), -math.pi)
    print(f"hfov {fov:g}, near {near:g} m, x + {dx:g} m: {time.perf_counter() - t:.3f} s", flush=True)
