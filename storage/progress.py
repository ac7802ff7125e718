"""Progress bars that redraw in a terminal and write plain lines to a file.

`progress_bar(...)` is tqdm's bar when stderr is a terminal; otherwise (a log file, a pipe, compose's log) the same
bar writes one plain line per refresh, at most every `file_every_s` seconds, with no carriage-return redraws.
"""

from __future__ import annotations

import sys

from tqdm import tqdm

FILE_EVERY_S = 30.0
"""Seconds between the plain lines a bar writes when its output is not a terminal."""


class PlainLines:
    """A stream for tqdm that turns its redraws into whole lines (no '\\r', no ANSI cursor moves)."""

    def __init__(self, stream=None):
        self.stream = stream

    def write(self, s: str) -> None:
        out = self.stream or sys.stderr
        text = s.replace("\r", "").replace("\x1b[A", "").strip()
        if text:
            out.write(text + "\n")

    def flush(self) -> None:
        (self.stream or sys.stderr).flush()


def progress_bar(*, stream=None, file_every_s: float = FILE_EVERY_S, **kw) -> tqdm:
    """tqdm(**kw) on stderr (or `stream`): redrawn in a terminal, plain lines every file_every_s otherwise."""
    out = stream or sys.stderr
    if hasattr(out, "isatty") and out.isatty():
        return tqdm(file=out, **kw)
    kw["mininterval"] = max(kw.get("mininterval", 0.1), file_every_s)
    kw.setdefault("ncols", 120)
    return tqdm(file=PlainLines(out), dynamic_ncols=False, **{k: v for k, v in kw.items() if k != "dynamic_ncols"})
