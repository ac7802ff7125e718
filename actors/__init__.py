"""The simulator side: generated houses, PyBullet worlds, the Gymnasium env, rollouts and the actor process."""

import gymnasium as gym

if "selfnav/House-v0" not in gym.registry:
    gym.register(id="selfnav/House-v0", entry_point="actors.env:HouseEnv")
