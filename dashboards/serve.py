"""A local Rerun web viewer for `selfnav train --dashboard`: `rerun --serve-web` bound to 127.0.0.1, a gRPC port the
run streams to and an HTTP port a browser opens."""

from __future__ import annotations

import os
import shutil
import socket
import subprocess
import sys
import time
from dataclasses import dataclass
from urllib.parse import quote


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _listening(port: int) -> bool:
    with socket.socket() as s:
        s.settimeout(0.5)
        return s.connect_ex(("127.0.0.1", port)) == 0


def rerun_binary() -> str:
    """The `rerun` command of this environment (beside the Python that runs selfnav), else the one on PATH."""
    here = os.path.join(os.path.dirname(sys.executable), "rerun")
    found = here if os.path.exists(here) else shutil.which("rerun")
    if not found:
        raise FileNotFoundError("the `rerun` command (from rerun-sdk) was not found beside this Python or on PATH")
    return found


@dataclass
class Viewer:
    proc: subprocess.Popen
    grpc_url: str
    """Where the run streams (its --rerun target)."""
    web_url: str
    """What a browser opens: the web viewer, connected to grpc_url."""

    def close(self) -> None:
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.proc.kill()


def start_viewer(grpc_port: int | None = None, web_port: int | None = None, timeout_s: float = 60.0) -> Viewer:
    """Start `rerun --serve-web --bind 127.0.0.1` and wait until both its ports accept connections."""
    grpc_port, web_port = grpc_port or _free_port(), web_port or _free_port()
    proc = subprocess.Popen([rerun_binary(), "--serve-web", "--bind", "127.0.0.1", "--port", str(grpc_port),
                             "--web-viewer-port", str(web_port)], stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    grpc_url = f"rerun+http://127.0.0.1:{grpc_port}/proxy"
    viewer = Viewer(proc, grpc_url, f"http://127.0.0.1:{web_port}/?url={quote(grpc_url, safe='')}")
    deadline = time.monotonic() + timeout_s
    while not (_listening(grpc_port) and _listening(web_port)):
        if proc.poll() is not None or time.monotonic() > deadline:
            viewer.close()
            raise RuntimeError(f"the Rerun viewer did not start on 127.0.0.1:{grpc_port} and :{web_port}")
        time.sleep(0.2)
    return viewer
