"""Runs the import-linter contract in pyproject.toml (`selfnav layers import downward`).

The distribution maps top-level folders to `selfnav.<folder>`, which import-linter cannot see by walking
`selfnav/`; so this lays out a view of the installed package (a folder of symlinks) in a temporary directory, puts it
first on the path and lints that. `python tests/layers.py` prints import-linter's report; exit status 0 when every
contract holds.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
import tomllib

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def package_view(dest: str, copy: bool = False) -> str:
    """A `selfnav` tree under dest whose subpackages link to (or, with copy, are copies of) the folders pyproject
    maps them to."""
    with open(os.path.join(ROOT, "pyproject.toml"), "rb") as f:
        dirs = tomllib.load(f)["tool"]["setuptools"]["package-dir"]
    for package, folder in sorted(dirs.items()):
        path = os.path.join(dest, *package.split("."))
        if package == "selfnav":
            os.makedirs(path)
            for name in os.listdir(os.path.join(ROOT, folder)):
                src = os.path.join(ROOT, folder, name)
                own_package = not os.path.islink(src) and os.path.isfile(os.path.join(src, "__init__.py"))
                if own_package and copy:  # a subpackage that lives in selfnav/ itself (selfnav.cli)
                    shutil.copytree(src, os.path.join(path, name), ignore=shutil.ignore_patterns("__pycache__"))
                elif name.endswith(".py") or own_package:
                    os.symlink(src, os.path.join(path, name))
        elif copy:
            shutil.copytree(os.path.join(ROOT, folder), path, ignore=shutil.ignore_patterns("__pycache__"))
        else:
            os.symlink(os.path.join(ROOT, folder), path)
    return dest


def lint(view: str | None = None) -> subprocess.CompletedProcess:
    """import-linter on a package view (default: a fresh one of this checkout)."""
    if view is None:
        with tempfile.TemporaryDirectory() as tmp:
            return lint(package_view(tmp))
    env = {**os.environ, "PYTHONPATH": view}
    exe = os.path.join(os.path.dirname(sys.executable), "lint-imports")
    return subprocess.run([exe, os.path.join(ROOT, "pyproject.toml"), "--no-cache"], cwd=view, env=env,
                          capture_output=True, text=True, timeout=120)


if __name__ == "__main__":
    res = lint()
    print(res.stdout + res.stderr)
    sys.exit(res.returncode)
