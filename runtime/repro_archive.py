"""A reproduction's small results, kept in a second folder as each house and seed finishes (`reproduce --archive`).

One house and seed of every method takes over an hour on 2 cores, so a reproduction of several is often split
across sessions or machines whose run folders (checkpoints, recordings) do not survive. Once a house and seed is
evaluated in full, the files its report needs are copied to the archive in the run folder's own layout:

    house_<h>/evalset.npz, evalset_curve.npz, timings.json, hosts.json
    house_<h>/[seed_<s>/]<method>/eval.json, curve.json, config.json, rnet_eval.json, graph.json (those it has)
    house_<h>/[seed_<s>/]<method>/metrics.jsonl   only the columns the report plots (see METRIC_COLUMNS)

Before a house is run, what the archive has and the run folder lacks is copied back (timings and hosts merged), and a seed
evaluated in full is then reused without its checkpoints. The archive is itself a folder that `reproduce
--report-only --out ARCHIVE` writes the report of. It is small enough to commit (692 KB for the first seed of a
house, eval sets included).
"""

from __future__ import annotations

import filecmp
import json
import os
import shutil

from selfnav.evaluation.hosts import HOSTS, load_hosts, merge_hosts
from selfnav.storage.atomic import atomic_write_text

HOUSE_FILES = ("evalset.npz", "evalset_curve.npz")
RUN_FILES = ("eval.json", "curve.json", "config.json", "rnet_eval.json", "graph.json")
METRIC_COLUMNS = ("stage", "update", "env_steps")  # and every episode/... and reward/... column
TIMINGS = "timings.json"


class ArchiveMismatch(ValueError):
    """The archive holds another reproduction's files than the run folder (e.g. another eval set)."""


def _metric_row(row: dict) -> dict:
    return {k: v for k, v in row.items() if k in METRIC_COLUMNS or k.startswith(("episode/", "reward/"))}


def _copy_metrics(src: str, dst: str) -> None:
    with open(src) as f:
        rows = [json.dumps(_metric_row(json.loads(line))) for line in f if line.strip()]
    atomic_write_text(dst, "".join(r + "\n" for r in rows))


def _merge_timings(archive: str, run: str, dst: str) -> None:
    """Write to dst the archive's timings with the run folder's on top (its figures win where both have a part)."""
    merged = {}
    for path in (archive, run):
        if os.path.exists(path):
            with open(path) as f:
                merged.update(json.load(f))
    os.makedirs(os.path.dirname(dst), exist_ok=True)
    atomic_write_text(dst, json.dumps(merged, indent=1))


def _merge_host_files(archive: str, run: str, dst: str) -> None:
    """Write to dst the records of both hosts files, each once."""
    os.makedirs(os.path.dirname(dst), exist_ok=True)
    atomic_write_text(dst, json.dumps(merge_hosts(load_hosts(archive), load_hosts(run)), indent=1))


MERGED = {TIMINGS: _merge_timings, HOSTS: _merge_host_files}
"""House files that both the archive and a run folder may hold, each merged by its function (archive, run, dst)."""


def save_seed(house_folder: str, seed_folder: str, archive_house: str) -> list[str]:
    """Copy one finished house and seed's small results (and the house's eval sets and timings) from the run folder
    to the archive; the archive's paths written."""
    written = []
    os.makedirs(archive_house, exist_ok=True)
    for name in HOUSE_FILES:
        src = os.path.join(house_folder, name)
        if os.path.exists(src):
            dst = os.path.join(archive_house, name)
            shutil.copyfile(src, dst)
            written.append(dst)
    for name, merge in MERGED.items():
        if os.path.exists(os.path.join(house_folder, name)):
            dst = os.path.join(archive_house, name)
            merge(dst, os.path.join(house_folder, name), dst)
            written.append(dst)
    rel = os.path.relpath(seed_folder, house_folder)
    for method in sorted(os.listdir(seed_folder)):
        run = os.path.join(seed_folder, method)
        if not os.path.isdir(run) or method.startswith("seed_"):
            continue
        dst_run = os.path.normpath(os.path.join(archive_house, rel, method))
        os.makedirs(dst_run, exist_ok=True)
        for name in (*RUN_FILES, "metrics.jsonl"):
            src, dst = os.path.join(run, name), os.path.join(dst_run, name)
            if not os.path.exists(src):
                continue
            if name == "metrics.jsonl":
                _copy_metrics(src, dst)
            else:
                shutil.copyfile(src, dst)
            written.append(dst)
    return written


def restore_house(archive_house: str, house_folder: str) -> list[str]:
    """Copy what the archive has of a house and the run folder lacks into the run folder (timings merged, the run
    folder's own figures kept); the run folder's paths written. An eval set that differs between the two is an
    ArchiveMismatch: the seeds of one house must share one."""
    if not os.path.isdir(archive_house):
        return []
    written = []
    for root, _dirs, files in os.walk(archive_house):
        for name in sorted(files):
            src = os.path.join(root, name)
            dst = os.path.join(house_folder, os.path.relpath(src, archive_house))
            if name in MERGED and root == archive_house:
                MERGED[name](src, dst, dst)
                continue
            if os.path.exists(dst):
                if name in HOUSE_FILES and not filecmp.cmp(src, dst, shallow=False):
                    raise ArchiveMismatch(f"{dst} differs from the archive's {src}: they belong to two "
                                          "reproductions; use another --out or --archive")
                continue
            os.makedirs(os.path.dirname(dst), exist_ok=True)
            shutil.copyfile(src, dst)
            written.append(dst)
    return written
