"""Atomic writes: a temporary file in the same folder, fsync, then rename, so a crash never leaves a torn file."""

from __future__ import annotations

import os
import tempfile


def _atomic(path: str, mode: str, write) -> None:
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

    _atomic(path, "wb", lambda f: torch.save(obj, f))


def atomic_write_text(path: str, text: str) -> None:
    _atomic(path, "w", lambda f: f.write(text))
