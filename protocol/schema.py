"""Message schemas, version 1: every field with its type, every array with its dtype and shape.

Shapes use symbols: every array of one message that names the same symbol must agree on its size (T steps, H x W
images, J memory entries of D features, G goal images, S reward sources). `None` in a shape means any size.
"""

from __future__ import annotations

SCHEMA_VERSION = 1

REWARD_SOURCES = ("curiosity", "ec", "sparse_nav", "dense_nav", "oracle_coverage", "oracle_goal", "oracle_progress")
"""Every reward the actors compute, by source. Intrinsic ones first; `oracle_` ones use ground truth and are only
for the supervised baselines."""

REWARD_INDEX = {name: i for i, name in enumerate(REWARD_SOURCES)}
"""The column of each source in a trajectory's `rewards` [T, S]."""

NO_PATH = -1.0
"""A `goal_dist` where the memory graph has no path to the goal."""

# name -> (dtype, shape, required)
TRAJ_ARRAYS = {
    "obs": ("uint8", ("T", "H", "W", 3), True),
    "actions": ("int64", ("T",), True),
    "logp": ("float32", ("T",), True),
    "values": ("float32", ("T",), True),
    "rewards": ("float32", ("T", "S"), True),
    "dones": ("bool", ("T",), True),
    "t": ("int64", ("T",), True),
    "goal_id": ("int64", ("T",), False),
    "pose": ("float64", ("T", 4), True),  # ground truth x, y, z, yaw: metrics and dashboards only
    "feat": ("float32", ("T", "D"), False),  # g(x_t), for policies that see g (policy.see_g)
    # the distance from x_t to its goal, the auxiliary loss's target (ppo.distance_coef): memory-graph edges (ours)
    # or true metres (eval-set goals); -1 where the graph has no path (arrays hold finite values only)
    "goal_dist": ("float32", ("T",), False),
    # on the last chunk of an episode only:
    "mem": ("float32", ("J", "D"), False),
    "mem_step": ("int64", ("J",), False),
    "goal_images": ("uint8", ("G", "H", "W", 3), False),
    "goal_feats": ("float32", ("G", "D"), False),  # g(x*) of each goal view (policy.see_g)
    "last_value": ("float32", (), False),
}

WALK_ARRAYS = {
    "obs": ("uint8", ("T", "H", "W", 3), True),
    "t": ("int64", ("T",), True),
    "pose": ("float64", ("T", 4), True),
}

SCHEMAS = {
    "traj": {
        "meta": {"run": str, "actor": str, "episode": int, "chunk": int, "last": bool, "stage": str,
                 "policy_version": int, "sources": list, "episode_stats": dict},
        "arrays": TRAJ_ARRAYS,
        "open_arrays": False,
    },
    "walk": {
        "meta": {"run": str, "actor": str, "walk": int, "chunk": int, "last": bool},
        "arrays": WALK_ARRAYS,
        "open_arrays": False,
    },
    "weights": {
        "meta": {"run": str, "model": str, "version": int, "checksum": str},
        "arrays": {},
        "open_arrays": True,  # one array per tensor, any float32/int64 shape
    },
    "control": {
        "meta": {"run": str, "stage": str, "command": str, "seq": int, "versions": dict},
        "arrays": {},
        "open_arrays": False,
    },
    "stats": {
        "meta": {"run": str, "role": str, "id": str, "values": dict},
        "arrays": {},
        "open_arrays": False,
    },
}

OPEN_DTYPES = ("float32", "int64")
COMMANDS = ("run", "pause", "stop")
STAGES = ("rnet", "explore", "navigate", "done")
