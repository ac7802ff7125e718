"""A child process of the launcher runs the selfnav its parent imported, not a `selfnav` in its working directory
(a reproduction run from a frozen worktree, launched from the checkout being edited, stays frozen)."""

import os
import subprocess
import sys

from selfnav.runtime.child import package_root, selfnav_argv, selfnav_env


def test_a_child_started_beside_another_checkout_imports_the_parents_package(tmp_path):
    decoy = tmp_path / "selfnav"
    decoy.mkdir()
    (decoy / "__init__.py").write_text("raise SystemExit('imported the selfnav of the working directory')\n")
    (decoy / "__main__.py").write_text("")
    r = subprocess.run(selfnav_argv("--help"), cwd=tmp_path, env=selfnav_env(), capture_output=True, text=True,
                       timeout=300)
    assert r.returncode == 0 and "working directory" not in r.stderr, r.stderr
    assert "usage: selfnav" in r.stdout
    probe = subprocess.run([sys.executable, "-P", "-c", "import selfnav; print(selfnav.__file__)"], cwd=tmp_path,
                           env=selfnav_env(), capture_output=True, text=True, timeout=300)
    assert probe.stdout.strip() == os.path.join(package_root(), "selfnav", "__init__.py"), probe.stderr


def test_the_package_root_goes_first_on_pythonpath_and_the_rest_is_kept():
    env = selfnav_env({"PYTHONPATH": os.pathsep.join(["/elsewhere", package_root(), ""]), "HOME": "/h"})
    assert env["PYTHONPATH"].split(os.pathsep) == [package_root(), "/elsewhere"]
    assert env["HOME"] == "/h"
    assert selfnav_env({})["PYTHONPATH"] == package_root()
