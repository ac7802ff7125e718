"""The simulator side: generated houses, PyBullet worlds, the Gymnasium env, rollouts and the actor process."""

import ctypes
import os
import sys


def _import_pybullet_quietly():
    """pybullet prints its build time on stdout at import; send it to stderr so JSON on stdout stays clean."""
    if "pybullet" in sys.modules:
        return
    sys.stdout.flush()
    saved = os.dup(1)
    try:
        os.dup2(2, 1)
        import pybullet  # noqa: F401

        try:
            ctypes.CDLL(None).fflush(None)
        except (OSError, AttributeError):
            pass
    finally:
        os.dup2(saved, 1)
        os.close(saved)


_import_pybullet_quietly()

import gymnasium as gym  # noqa: E402

if "selfnav/House-v0" not in gym.registry:
    gym.register(id="selfnav/House-v0", entry_point="actors.env:HouseEnv")
