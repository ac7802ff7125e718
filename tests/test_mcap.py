"""Recordings as data: the random walks in a wire recording train R offline as well as the live stream does, and
a truncated or corrupt recording is named in a clear error while its readable part stays usable."""

from __future__ import annotations

import json
import re

import pytest

from selfnav.agent.config import preset
from selfnav.dashboards.mcap_record import RecordingError, summarize, walks_from_recordings
from selfnav.runtime.runs import run_debug


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    out = tmp_path_factory.mktemp("rec")
    run, wire = str(out / "run"), str(out / "wire.mcap")
    run_debug(preset("tiny"), 1, run, progress=False, quiet=True, record=wire)
    return run, wire, out


def _accuracy(cli, folder: str) -> float:
    r = cli("rnet", "eval", folder, "--json")
    assert r.returncode == 0, r.stderr[-2000:]
    return json.loads(r.stdout)["temporal"]["pair_accuracy"]


def test_recorded_walks_train_r_offline_as_the_live_stream_does(recorded, cli):
    run, wire, out = recorded
    live = re.search(r"training R on (\d+) frames of (\d+) walks", open(f"{run}/log.txt").read())
    walks, report = walks_from_recordings([wire])
    assert report == {"files": 1, "walks": int(live.group(2)), "frames": int(live.group(1)), "incomplete_walks": 0}
    r = cli("rnet", "train", "--preset", "tiny", "--house", "1", "--out", str(out / "offline"), "--from-mcap",
            wire)
    assert r.returncode == 0, r.stderr[-2000:]
    res = json.loads(r.stdout.splitlines()[-1])
    assert res["frames"] == int(live.group(1)) and res["from_mcap"]["problems"] == []
    # the same data and the same recipe: R's held-out accuracy on the same fresh walks agrees (the two differ in
    # their initial weights only)
    assert abs(_accuracy(cli, str(out / "offline")) - _accuracy(cli, run)) < 0.1


def test_a_truncated_recording_is_named_and_its_readable_part_used(recorded, tmp_path, cli):
    _, wire, _ = recorded
    data = open(wire, "rb").read()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[:-100])  # the summary and footer lost: every chunk before them still reads
    with pytest.raises(RecordingError, match=re.escape(str(cut)) + r": unreadable after \d+ messages"):
        summarize(str(cut))
    problems = []
    walks, report = walks_from_recordings([str(cut)], problems)
    assert report["walks"] == len(walks) > 0 and len(problems) == 1 and str(cut) in problems[0]
    r = cli("replay", str(cut), "--json")
    assert r.returncode == 2 and f"selfnav replay: {cut}: unreadable after" in r.stderr
    assert json.loads(r.stdout)["messages"] > 0
    r = cli("rnet", "train", "--preset", "tiny", "--house", "1", "--out", str(tmp_path / "r"), "--from-mcap",
            str(cut), "--set", "rnet.epochs=1")
    assert r.returncode == 0 and f"{cut}: unreadable after" in r.stderr and "training on what came before" in r.stderr


def test_a_corrupt_or_empty_recording_gives_a_clear_error(recorded, tmp_path, cli):
    _, wire, _ = recorded
    data = bytearray(open(wire, "rb").read())
    data[len(data) // 3] ^= 0xFF  # inside a chunk: its CRC fails
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(bytes(data))
    problems = []
    walks_from_recordings([str(bad)], problems)
    assert len(problems) == 1 and "crc validation failed" in problems[0] and str(bad) in problems[0]
    stub = tmp_path / "stub.mcap"
    stub.write_bytes(data[:30])
    r = cli("rnet", "train", "--preset", "tiny", "--house", "1", "--out", str(tmp_path / "r"), "--from-mcap",
            str(stub))
    assert r.returncode != 0 and f"no complete random walk in {stub}" in r.stderr
    r = cli("rnet", "train", "--preset", "tiny", "--out", str(tmp_path / "r"), "--from-mcap", str(tmp_path / "x"))
    assert r.returncode != 0 and f"--from-mcap {tmp_path / 'x'}: no such file" in r.stderr
