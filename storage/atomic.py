"""Atomic writes: a temporary file in the same folder, fsync, then rename, so a crash never leaves a torn file."""

from __future__ import annotations

import os
import tempfile


def atomic_write(path: str, mode: str, write) -> None:
    """write(f) into a temporary file beside `path` opened with `mode`, fsync, then rename it to `path`."""
    d = os.path.dirname(os.path.abspath(path))
    os.makedirs(d, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=d, prefix=".tmp-", suffix=os.path.basename(path))
    os.close(fd)
    try:
        with open(tmp, mode) as f:
            write(f)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def atomic_save(obj, path: str) -> None:
    import torch  # here, so that text writers (evaluation.timing) need not load torch

    atomic_write(path, "wb", lambda f: torch.save(obj, f))


def atomic_write_text(path: str, text: str) -> None:
    atomic_write(path, "w", lambda f: f.write(text))
