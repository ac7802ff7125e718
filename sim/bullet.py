"""PyBullet, imported so that its build banner goes to stderr: JSON printed on stdout stays clean."""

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

import pybullet  # noqa: E402  (already loaded above; this binds the name)
