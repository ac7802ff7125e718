"""Atomic writes: a temporary file in the same folder, fsync, rename, then fsync the folder, so a crash never leaves
a torn file (a SIGKILL between the two can leave a `.tmp-*` file, which `remove_stale_tmp` clears on resume)."""

from __future__ import annotations

import os
import tempfile

TMP_PREFIX = ".tmp-"
"""The name prefix of an atomic write's temporary file."""


def atomic_write(path: str, mode: str, write) -> None:
    """write(f) into a temporary file beside `path` opened with `mode`, fsync, then rename it to `path`."""
    d = os.path.dirname(os.path.abspath(path))
    os.makedirs(d, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=d, prefix=TMP_PREFIX, suffix=os.path.basename(path))
    os.close(fd)
    try:
        with open(tmp, mode) as f:
            write(f)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
        _fsync_dir(d)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)



def _fsync_dir(d: str) -> None:
    """Make a rename in folder d durable (the folder's entry, not only the file's bytes)."""
    fd = os.open(d, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def remove_stale_tmp(folder: str) -> list[str]:
    """Delete the temporary files an interrupted atomic write left in `folder` (call it only when no other process
    writes there, e.g. when a run resumes); returns their names."""
    if not os.path.isdir(folder):
        return []
    names = sorted(n for n in os.listdir(folder) if n.startswith(TMP_PREFIX))
    for n in names:
        os.unlink(os.path.join(folder, n))
    return names


def trim_jsonl(path: str, keep: int, orphans: str) -> int:
    """Keep the first `keep` lines of the JSON-lines file `path`; the lines after them are appended to `orphans`
    (nothing is lost) and the file is rewritten atomically. Returns the number of lines moved."""
    if not os.path.exists(path):
        return 0
    with open(path, "rb") as f:
        lines = f.read().splitlines(keepends=True)
    if len(lines) <= keep:
        return 0
    extra = lines[keep:]
    with open(orphans, "ab") as f:
        f.writelines(line if line.endswith(b"\n") else line + b"\n" for line in extra)
        f.flush()
        os.fsync(f.fileno())
    atomic_write(path, "wb", lambda f: f.writelines(lines[:keep]))
    return len(extra)


def atomic_save(obj, path: str) -> None:
    import torch  # here, so that text writers (evaluation.timing) need not load torch

    atomic_write(path, "wb", lambda f: torch.save(obj, f))


def atomic_write_text(path: str, text: str) -> None:
    atomic_write(path, "w", lambda f: f.write(text))
