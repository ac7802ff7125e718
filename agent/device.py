"""Where a process runs its networks: `--device auto|cpu|cuda[:N]` of the learner (R training, PPO) and the actors
(batched inference). `auto` takes CUDA when torch sees a CUDA device, else the CPU."""

from __future__ import annotations

import torch

DEVICE_CHOICES = ("auto", "cpu", "cuda")


class DeviceError(ValueError):
    """A device that this process cannot use (named in the message)."""


def resolve_device(name: str, flag: str = "--device") -> torch.device:
    """The torch device for `name`: auto, cpu, cuda or cuda:N. Raises DeviceError naming the problem (and `flag`,
    the option it came from)."""
    if name == "auto":
        return torch.device("cuda" if torch.cuda.is_available() else "cpu")
    if name == "cpu":
        return torch.device("cpu")
    if name == "cuda" or (name.startswith("cuda:") and name[5:].isdigit()):
        if not torch.cuda.is_available():
            build = f"a CUDA {torch.version.cuda} build" if torch.version.cuda else "a CPU-only build"
            raise DeviceError(f"{flag} {name}: torch {torch.__version__} ({build}) sees no CUDA device; use "
                              "--device cpu or auto, or install the CUDA build of torch on a GPU host")
        index = int(name[5:]) if ":" in name else 0
        if index >= torch.cuda.device_count():
            raise DeviceError(f"{flag} {name}: only {torch.cuda.device_count()} CUDA device(s) are visible")
        return torch.device(name)
    raise DeviceError(f"{flag} must be auto, cpu, cuda or cuda:N, got {name!r}")


def model_device(model: torch.nn.Module) -> torch.device:
    """The device of a model's parameters (the CPU for a model without any)."""
    p = next(model.parameters(), None)
    return p.device if p is not None else torch.device("cpu")
