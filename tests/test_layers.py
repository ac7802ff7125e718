"""The package map: one import name, layers that import downward (the import-linter contract), no stray top-level
names."""

import os
import re
import subprocess
import sys
import zipfile

from layers import ROOT, lint, package_view

FOLDERS = ("actors", "agent", "dashboards", "evaluation", "learner", "protocol", "runtime", "selfnav", "sim",
           "storage")


def test_the_layers_contract_holds():
    res = lint()
    assert res.returncode == 0, res.stdout + res.stderr
    assert "1 kept, 0 broken" in res.stdout


def test_the_contract_catches_an_upward_import(tmp_path):
    view = package_view(str(tmp_path), copy=True)
    with open(os.path.join(view, "selfnav", "protocol", "codec.py"), "a") as f:
        f.write("\nimport selfnav.learner.core  # noqa: E402  (the protocol reaching up into the learner)\n")
    res = lint(view)
    assert res.returncode != 0
    assert "BROKEN" in res.stdout and "selfnav.protocol.codec -> selfnav.learner.core" in res.stdout


def test_no_module_imports_a_bare_folder_name():
    bare = re.compile(r"^\s*(from|import) (actors|agent|dashboards|deploy|evaluation|learner|protocol|runtime|sim|"
                      r"storage)(\.|\s|$)")
    found = []
    for folder in (*FOLDERS, "tests"):
        for dirpath, _, files in os.walk(os.path.join(ROOT, folder)):
            for name in files:
                if name.endswith(".py"):
                    path = os.path.join(dirpath, name)
                    with open(path) as f:
                        found += [f"{os.path.relpath(path, ROOT)}:{i}" for i, line in enumerate(f, 1)
                                  if bare.match(line)]
    assert found == []


def test_the_wheel_installs_one_import_name(tmp_path):
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q", "-w",
                    str(tmp_path), ROOT], check=True, capture_output=True, timeout=300)
    (wheel,) = [p for p in os.listdir(tmp_path) if p.endswith(".whl")]
    names = zipfile.ZipFile(tmp_path / wheel).namelist()
    assert {n.split("/")[0] for n in names} == {"selfnav", f"{wheel.split('-')[0]}-{wheel.split('-')[1]}.dist-info"}
    for sub in FOLDERS:
        if sub != "selfnav":
            assert f"selfnav/{sub}/__init__.py" in names
    assert "selfnav/cli/__init__.py" in names and "selfnav/actors/core.py" in names and "selfnav/sim/env.py" in names
