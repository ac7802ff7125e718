"""The simulator: houses as plain data (`houses`) from a seeded generator (`housegen`, `textures`), the PyBullet
world and its renderer (`world`), ground-truth geometry (`geometry`: navigable grid, swept-circle collisions,
geodesics, floors, coverage), the Gymnasium env (`env`), top-down maps (`topdown`), random walks (`rollout`) and
eval-set goals (`evalset`).

Importing this package registers `selfnav/House-v0` (its entry point loads PyBullet only when an env is made).
"""

import gymnasium as gym

if "selfnav/House-v0" not in gym.registry:
    gym.register(id="selfnav/House-v0", entry_point="selfnav.sim.env:HouseEnv")
