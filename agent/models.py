"""The set of models one run trains, built from its config, and their conversion to and from plain arrays."""

from __future__ import annotations

import numpy as np
import torch

from selfnav.agent.config import Config
from selfnav.agent.nets import ReachabilityNet, make_policy

MODEL_NAMES = ("rnet", "explore", "navigate")


def explore_kind(cfg: Config) -> str:
    return "explore" if cfg.stages.explore_policy == "smb" else "explore_nomem"


def navigate_kind(cfg: Config) -> str:
    return "navigate" if cfg.stages.navigate_policy == "smb" else "navigate_ff"


def build_models(cfg: Config) -> dict[str, torch.nn.Module]:
    rnet = ReachabilityNet(cfg.rnet.g_width, cfg.rnet.f_hidden)
    return {"rnet": rnet, "explore": make_policy(explore_kind(cfg), cfg, rnet.feat_dim),
            "navigate": make_policy(navigate_kind(cfg), cfg, rnet.feat_dim)}


def to_arrays(model: torch.nn.Module) -> dict[str, np.ndarray]:
    out = {}
    for k, v in model.state_dict().items():
        a = v.detach().cpu().numpy()
        out[k] = a.astype(np.int64) if a.dtype.kind in "iub" else a.astype(np.float32)
    return out


def load_arrays(model: torch.nn.Module, arrays: dict[str, np.ndarray]) -> None:
    """Load weights sent as arrays; raises ValueError naming missing, unexpected or mis-shaped tensors."""
    sd = model.state_dict()
    missing, extra = set(sd) - set(arrays), set(arrays) - set(sd)
    if missing or extra:
        raise ValueError(f"weights do not fit the model: missing {sorted(missing)[:5]}, unexpected "
                         f"{sorted(extra)[:5]}")
    new = {}
    for k, ref in sd.items():
        a = arrays[k]
        if tuple(a.shape) != tuple(ref.shape):
            raise ValueError(f"weights do not fit the model: {k} has shape {tuple(a.shape)}, expected "
                             f"{tuple(ref.shape)}")
        new[k] = torch.from_numpy(np.array(a)).to(ref.dtype)
    model.load_state_dict(new)
