"""Wall-clock time per part of a reproduction, kept across reruns and interruptions (no torch: cheap to import)."""

from __future__ import annotations

import contextlib
import json
import os
import threading
import time

from selfnav.storage.atomic import atomic_write_text


class PartTimer:
    """Wall-clock seconds per part of a house's reproduction, kept in a JSON file across reruns. Callers time a part
    only when it runs, so a reused part keeps the time it first took, and a finished part run again (a later
    evaluation added to a finished seed) adds its time to it. While a part runs, its elapsed time is saved every
    `beat_s` seconds to `<file>.partial.json`; a part interrupted (even by kill -9) and resumed later counts that
    time too, to within `beat_s`. A part started afresh (`fresh=True`: its interrupted attempt left nothing to resume
    from, or was removed) does not: the figure is the time of the work its result came from."""

    def __init__(self, path: str, beat_s: float = 30.0):
        self.path, self.partial_path, self.beat_s = path, os.path.splitext(path)[0] + ".partial.json", beat_s
        self.parts: dict[str, float] = self._load(path)
        self.partial: dict[str, float] = self._load(self.partial_path)

    @staticmethod
    def _load(path: str) -> dict:
        if not os.path.exists(path):
            return {}
        try:
            with open(path) as f:
                d = json.load(f)
            if not isinstance(d, dict) or not all(isinstance(v, (int, float)) for v in d.values()):
                raise ValueError("expected an object of seconds per part")
        except ValueError as e:
            raise ValueError(f"{path}: not a timings file ({e}); remove it to time the remaining parts afresh") \
                from None
        return d

    def _save_partial(self):
        atomic_write_text(self.partial_path, json.dumps(self.partial, indent=1))

    @contextlib.contextmanager
    def __call__(self, part: str, fresh: bool = False):
        if fresh:
            self.partial.pop(part, None)
        before = self.partial.get(part, 0.0)  # spent on this part by earlier, interrupted runs
        t0 = time.time()
        stop = threading.Event()

        def beat():
            while not stop.wait(self.beat_s):
                self.partial[part] = round(before + time.time() - t0, 1)
                self._save_partial()

        th = threading.Thread(target=beat, daemon=True)
        th.start()
        done = False
        try:
            yield
            done = True
        finally:
            stop.set()
            th.join()
            spent = round(before + time.time() - t0, 1)
            if done:
                self.parts[part] = round(self.parts.get(part, 0.0) + spent, 1)
                self.partial.pop(part, None)
                atomic_write_text(self.path, json.dumps(self.parts, indent=1))
            else:
                self.partial[part] = spent
            self._save_partial()
