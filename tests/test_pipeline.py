"""The whole pipeline at tiny size: debug mode, two actors over Zenoh, policy-lag masking, resume, bad input."""

import contextlib
import json
import os
import subprocess
import sys

import numpy as np
import pytest
import torch

from selfnav.agent.config import preset
from selfnav.learner.core import LearnerCore
from selfnav.protocol.schema import REWARD_SOURCES
from selfnav.runtime.runs import run_debug
from tests.conftest import wait_until


def _rows(out):
    with open(os.path.join(out, "metrics.jsonl")) as f:
        return [json.loads(line) for line in f]


def _explored(out):
    """The exploration updates in the run's metrics rows so far (none before its first row)."""
    if not os.path.exists(os.path.join(out, "metrics.jsonl")):
        return []
    return [r["update"] for r in _rows(out) if r["stage"] == "explore"]


def _temporary_files(out):
    """What interrupted atomic writes left in the run folder and its checkpoints."""
    return [n for d in (out, os.path.join(out, "checkpoints")) for n in os.listdir(d) if n.startswith(".tmp-")]


def test_debug_mode_runs_all_three_stages(tmp_path):
    cfg = preset("tiny")
    cfg.rnet.sampler, cfg.rnet.batch = "groups", 32  # the cpu presets' stage-1 sampler (the Zenoh tests use pairs)
    garbage = []

    def inject(t):  # a corrupt chunk and a truncated one on the trajectory key: dropped, counted, not fatal
        t.put("selfnav/debug/traj/a9", b"SNAV" + b"\x01\x00\x01\x00" + b"\xff" * 30)
        t.put("selfnav/debug/traj/a9", b"junk")
        garbage.append(2)

    core = run_debug(cfg, 1, str(tmp_path), n_actors=1, progress=False, quiet=True, inject=inject)
    assert core.stage == "done"
    assert core.versions == {"rnet": 0, "explore": cfg.stages.explore_updates, "navigate": cfg.stages.navigate_updates}
    stages = [r["stage"] for r in _rows(tmp_path)]
    assert stages == ["rnet"] + ["explore"] * cfg.stages.explore_updates + ["navigate"] * cfg.stages.navigate_updates
    for name in ("latest.pt", "final.pt", "stage_explore.pt", "stage_navigate.pt", "stage_done.pt"):
        assert os.path.exists(tmp_path / "checkpoints" / name)
    assert core.dropped.get("invalid") == 2
    assert json.loads((tmp_path / "config.json").read_text())["preset"] == "tiny"


@pytest.mark.parametrize("option", ["see_g", "goal_reach"])
def test_policies_that_see_g_train_and_act(option, tmp_path):
    """policy.see_g (and policy.goal_reach, which reads them through R's f): g(x_t) and g(x*) reach the policies in
    the actor, on the wire, in the batch and in evaluation. goal_reach's copy of f is the trained R's."""
    from selfnav.evaluation.agents import PolicyAgent
    from selfnav.evaluation.run_eval import evaluate

    cfg = preset("tiny")
    setattr(cfg.policy, option, True)
    seen = []

    def record(core):  # look at the last batch's inputs as the learner sees them
        eps = core.episodes
        if eps and "goal_images" in eps[0]:
            seen.append((eps[0]["feat"].shape, eps[0]["goal_feats"].shape))
        return False

    core = run_debug(cfg, 1, str(tmp_path / "run"), n_actors=1, progress=False, quiet=True, stop_when=record)
    D, nav = core.models["rnet"].feat_dim, core.models["navigate"]
    assert core.stage == "done" and nav.g_dim == (D if option == "see_g" else 0)
    if option == "goal_reach":
        assert torch.equal(nav.reach.wa, core.models["rnet"].f_a.weight) and nav.reach.wa.abs().sum() > 0
    (feat, goal_feats), *_ = seen
    assert feat[1] == D and goal_feats[1] == D and feat[0] == cfg.stages.nav_steps
    agent = PolicyAgent.from_run(str(tmp_path / "run"))
    res = evaluate(agent, agent.cfg, 1, str(tmp_path / "evalset.npz"), quiet=True)
    assert res["n_goals"] == cfg.stages.eval_goals and 0 <= res["spl"] <= 1
    # the navigation policy's output depends on g(x*): the same views with another goal feature act otherwise
    nav, step = agent.models["navigate"], agent.step
    view = np.zeros((cfg.env.height, cfg.env.width, 3), np.uint8)
    step.observe([view], [0])
    a, _ = step.policy("navigate", [view], [1], [view], torch.zeros(1, D))
    b, _ = step.policy("navigate", [view], [1], [view], torch.ones(1, D) * 5)
    assert not torch.allclose(a, b)


def test_the_navigation_stage_adds_the_hindsight_and_explorer_terms_where_set(tmp_path):
    """ppo.hindsight_coef and ppo.explorer_kl_coef reach the learner's navigation updates (the explorer as the
    reference), and only those: the exploration stage's rows carry neither term."""
    cfg = preset("tiny")
    cfg.ppo.hindsight_coef, cfg.ppo.explorer_kl_coef = 0.5, 0.5
    core = run_debug(cfg, 1, str(tmp_path), n_actors=1, progress=False, quiet=True)
    assert core.stage == "done"
    rows = _rows(tmp_path)
    nav = [r for r in rows if r["stage"] == "navigate"]
    assert len(nav) == cfg.stages.navigate_updates
    # (in tiny, R is barely trained and goals often last one step: the hindsight loss may have no step to use)
    assert all(r["losses/explorer_kl"] >= 0 and r["losses/hindsight"] >= 0 for r in nav)
    assert not any("losses/explorer_kl" in r or "losses/hindsight" in r for r in rows if r["stage"] == "explore")


def _episode(version, J=2, H=32):
    T = len(version)
    return {"obs": np.zeros((T, H, H, 3), np.uint8), "actions": np.zeros(T, np.int64), "logp": np.zeros(T, np.float32),
            "values": np.zeros(T, np.float32), "rewards": np.ones((T, len(REWARD_SOURCES)), np.float32),
            "dones": np.eye(T)[-1] > 0,
            "t": np.arange(T), "goal_id": np.full(T, -1), "version": np.asarray(version),
            "mem": np.zeros((J, 4), np.float32), "mem_step": np.arange(J), "stats": {}}


def test_policy_lag_masking(tmp_path):
    cfg = preset("tiny")
    cfg.ppo.max_policy_lag = 1
    core = LearnerCore(cfg, "r", str(tmp_path), log=lambda s: None)
    core.stage = "explore"
    eps = [_episode([5] * 6), _episode([2, 2, 3, 4, 4, 5]), _episode([5, 5, 5, 5])]
    batch, stale = core.make_batch(eps, version=5)
    # lag 1 at version 5: versions 4 and 5 count; the third episode is padded from 4 to 6 steps
    assert stale == 3
    assert batch["valid"].tolist() == [[True] * 6, [False, False, False, True, True, True], [True] * 4 + [False] * 2]
    assert batch["rewards"][0, 0].item() == 1.0  # only the stage's reward source (curiosity) is summed


def test_time_limit_bootstraps_from_the_critic(tmp_path):
    cfg = preset("tiny")
    cfg.ppo.gamma = 0.5
    core = LearnerCore(cfg, "r", str(tmp_path), log=lambda s: None)
    core.stage = "explore"
    cut, ended = _episode([0] * 3), _episode([0] * 3)
    cut["dones"][:] = False  # ran into the time limit
    cut["last_value"] = ended["last_value"] = 4.0  # V(x_T) from the actor
    batch, _ = core.make_batch([cut, ended, _episode([0] * 2)], version=0)
    # the cut episode's last reward gets gamma V(x_T) = 2; an episode that ended itself does not bootstrap
    assert batch["rewards"].tolist() == [[1.0, 1.0, 3.0], [1.0, 1.0, 1.0], [1.0, 1.0, 0.0]]
    assert batch["dones"][:, 2].all() and not batch["dones"][0, :2].any()
    assert batch["dones"][2, 1]  # a shorter episode closes before its padding
    cfg.ppo.navigate_gamma = 0.25  # the exploration stage keeps gamma; the navigation stage bootstraps with its own
    assert core.make_batch([cut], version=0)[0]["rewards"][0, 2].item() == 3.0
    core.stage = "navigate"
    cut["rewards"] = np.zeros((3, len(REWARD_SOURCES)), np.float32)
    assert core.make_batch([cut], version=0)[0]["rewards"][0, 2].item() == 1.0


def test_resume_restores_counters_and_weights(tmp_path):
    cfg = preset("tiny")
    cfg.stages.explore_updates = 2
    cfg.ppo.adv_norm = "running"
    out = str(tmp_path)
    stopped = run_debug(cfg, 1, out, progress=False, quiet=True,
                        stop_when=lambda c: c.counters["updates_explore"] >= 1)
    ck = torch.load(os.path.join(out, "checkpoints", "latest.pt"), weights_only=True)
    assert ck["counters"]["updates_explore"] == 1 and ck["stage"] == "explore"
    fresh = LearnerCore(cfg, "debug", out, seed=123, log=lambda s: None)
    fresh.load_checkpoint(os.path.join(out, "checkpoints", "latest.pt"))
    assert dict(fresh.counters) == dict(stopped.counters) == ck["counters"]
    # the optimiser (Adam moments, step counts), the schedule and both random generators as checkpointed
    for name, (opt, sched) in fresh.opt.items():
        want = ck["optim"][name][0]
        got = opt.state_dict()
        assert got["param_groups"] == want["param_groups"] and sched.state_dict() == ck["optim"][name][1]
        assert got["state"].keys() == want["state"].keys()
        for i in want["state"]:
            for k, v in want["state"][i].items():
                assert torch.equal(got["state"][i][k], v), (name, i, k)
    assert len(ck["optim"]["explore"][0]["state"]) > 0  # the explore optimiser had stepped
    assert fresh.rng.bit_generator.state == ck["rng"] and torch.equal(torch.get_rng_state(), ck["torch_rng"])
    assert fresh.versions == stopped.versions
    # the running advantage moments (ppo.adv_norm = running) as they were: the explore stage's saw its batch
    assert stopped.adv_moments["explore"].count > 0
    assert {k: m.state() for k, m in fresh.adv_moments.items()} == \
        {k: m.state() for k, m in stopped.adv_moments.items()}
    for name, m in fresh.models.items():
        for k, v in m.state_dict().items():
            assert torch.equal(v, stopped.models[name].state_dict()[k]), (name, k)
    done = run_debug(cfg, 1, out, progress=False, quiet=True, resume=True)
    assert done.stage == "done" and done.counters["updates_explore"] == 2
    assert done.counters["env_steps"] > stopped.counters["env_steps"]


def test_router_topology_as_in_compose(tmp_path):
    """The compose layout without Docker: a Python Zenoh router; learner and actor both connect to it, every process
    with the same credentials file (as compose mounts deploy/auth.txt) and the learner always started with --resume
    (as compose starts it). Once training has begun the router is killed (-9) and restarted: both reconnect. Then the
    learner is killed (-9) after its next update (checkpoint every update) and started again, as compose's
    `restart: on-failure` does: it goes on from its checkpoint, the actor (still running) rejoins, and the run
    finishes with one row per update."""
    import signal

    from selfnav.protocol.transport import write_auth_file
    from selfnav.runtime.runs import free_endpoint

    ep = free_endpoint()
    out = str(tmp_path / "run")
    auth = write_auth_file(str(tmp_path / "auth.txt"))
    py = [sys.executable, "-m", "selfnav"]
    common = ["--preset", "tiny", "--house", "1", "--run", f"routed{os.getpid()}", "--auth", auth]
    start_router = lambda: subprocess.Popen(py + ["router", "--listen", ep, "--auth", auth],  # noqa: E731
                                            stderr=subprocess.DEVNULL)
    lcmd = py + ["learner", *common, "--out", out, "--listen", "none", "--connect", ep, "--no-progress", "--resume",
                 "--set", "stages.explore_updates=8", "--set", "runtime.checkpoint_every=1"]
    router = start_router()
    actor = learner = None
    log = os.path.join(out, "log.txt")
    text = lambda: open(log).read() if os.path.exists(log) else ""  # noqa: E731
    try:
        learner = subprocess.Popen(lcmd, stderr=subprocess.DEVNULL)
        actor = subprocess.Popen(py + ["actor", *common, "--id", "auto", "--connect", ep, "--zenoh-mode", "client"],
                                 stderr=subprocess.DEVNULL)
        assert wait_until(lambda: "stage rnet -> explore" in text(), 150)
        router.kill()
        router.wait(timeout=20)
        assert wait_until(lambda: " left" in text(), 30)  # the learner saw the actor go
        router = start_router()
        assert wait_until(lambda: text().count(" joined") >= 2, 60)  # the actor came back through the new router
        at = len(_explored(out))
        assert wait_until(lambda: len(_explored(out)) > at, 120)
        learner.send_signal(signal.SIGKILL)
        learner.wait(timeout=30)
        ck = torch.load(os.path.join(out, "checkpoints", "latest.pt"), weights_only=True)
        assert ck["stage"] == "explore" and ck["counters"]["updates_explore"] < 8  # killed before the end
        learner = subprocess.Popen(lcmd, stderr=subprocess.PIPE, text=True)
        assert wait_until(lambda: "resumed from" in text(), 60)
        resumed = text().split("resumed from")[-1]
        assert f"'explore': {ck['versions']['explore']}" in resumed.splitlines()[0]  # where the checkpoint stood
        _, err = learner.communicate(timeout=240)
        assert learner.returncode == 0, err[-2000:]
        assert actor.wait(timeout=60) == 0
        resumed = text().split("resumed from")[-1]
        assert " joined" in resumed and "-> done" in resumed  # the actor rejoined the restarted learner
    finally:
        for p in (learner, actor, router):
            if p is not None and p.poll() is None:
                p.terminate()
                p.wait(timeout=20)
    assert _explored(out) == list(range(1, 9))  # no update counted twice
    assert not _temporary_files(out)


def test_rerun_recording_of_a_run_verifies(tmp_path):
    from selfnav.dashboards.rerun_view import record_run

    cfg = preset("tiny")
    run = str(tmp_path / "run")
    run_debug(cfg, 1, run, progress=False, quiet=True)
    rrd = str(tmp_path / "run.rrd")
    res = record_run(run, out_rrd=rrd)
    assert res["metrics_rows"] == 3 and res["steps"] == cfg.stages.nav_explore_steps and res["smb_entries"] >= 1
    rerun_bin = os.path.join(os.path.dirname(sys.executable), "rerun")
    proc = subprocess.run([rerun_bin, "rrd", "verify", rrd], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr[-2000:]


def test_mcap_records_the_wire_and_replays(tmp_path, cli):
    from selfnav.dashboards.mcap_record import replay_into, summarize

    cfg = preset("tiny")
    path = str(tmp_path / "wire.mcap")
    core = run_debug(cfg, 1, str(tmp_path / "run"), progress=False, quiet=True, record=path)
    s = summarize(path)
    assert s["by_type"]["walk"] > 0 and s["by_type"]["traj"] > 0 and s["by_type"]["weights"] >= 3
    assert s["by_type"].get("control", 0) >= 1
    # replaying the recorded stage-1 walks gives a fresh learner exactly the steps the live one received
    fresh = LearnerCore(cfg, "debug", str(tmp_path / "replay"), log=lambda s: None)
    replay_into(path, fresh)
    assert len(fresh.walks) == cfg.rnet.n_walks
    assert sum(len(w) for w in fresh.walks) == cfg.rnet.n_walks * cfg.rnet.walk_len
    assert core.counters["env_steps"] >= fresh.counters["env_steps"] > 0
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(open(path, "rb").read()[:200])
    proc = cli("replay", bad)
    assert proc.returncode == 2 and f"selfnav replay: {bad}: unreadable after 0 messages" in proc.stderr


def _children_with(text):
    """Processes whose command line matches the extended regex `text`."""
    out = subprocess.run(["pgrep", "-f", "--", text], capture_output=True, text=True).stdout.split()
    return [int(p) for p in out]


def _processes_of(run):
    """The learner and actors of the run named `run` (the whole name: `term12` is not `term123`)."""
    return _children_with(f"--run {run}( |$)")


def _sigint_default():
    """A child started from a background job inherits SIGINT ignored (so Python installs no Ctrl-C handler): give the
    launcher the terminal's default, as an interactive `selfnav train` has."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_DFL)


@contextlib.contextmanager
def _launched(tmp_path, run, *args, **popen):
    """`selfnav train` (tiny preset, over Zenoh) started in a subprocess until its exploration stage; yields the
    process and its log path, and leaves no process of the run behind."""
    import signal

    out = str(tmp_path / "run")
    proc = subprocess.Popen([sys.executable, "-m", "selfnav", "train", "--preset", "tiny", "--house", "1", "--out",
                             out, "--run", run, "--no-progress", "--set", "stages.explore_updates=500", *args],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, **popen)
    try:
        log = os.path.join(out, "log.txt")
        assert wait_until(lambda: os.path.exists(log) and "stage rnet -> explore" in open(log).read(), 120)
        yield proc, log
    finally:
        if proc.poll() is None:
            proc.kill()
        for pid in _processes_of(run):
            os.kill(pid, signal.SIGKILL)


def _assert_stops(proc, sig, run, log):
    proc.send_signal(sig)
    assert proc.wait(timeout=60) == 130  # EXIT_STOPPED: the run did not finish, --resume goes on
    assert wait_until(lambda: not _processes_of(run), 30)  # no learner or actor left behind
    assert os.path.exists(os.path.join(os.path.dirname(log), "checkpoints", "latest.pt"))


def test_launcher_restarts_a_killed_actor_and_stops_on_ctrl_c(tmp_path):
    """Also: the run seed (--seed 3) reaches the learner and every actor, a restarted actor getting a new one
    (1000 + 17 i + 100003 * 3 + 10000019 restarts, worked by hand)."""
    import signal

    run = f"kill{os.getpid()}"
    with _launched(tmp_path, run, "--actors", "2", "--seed", "3", preexec_fn=_sigint_default) as (proc, log):
        assert len(_children_with(f"learner .*--run {run} .*--seed 3( |$)")) == 1
        assert len(_children_with(f"--run {run} --id a0 .*--seed 301009( |$)")) == 1
        victims = _children_with(f"--run {run} --id a1 .*--seed 301026( |$)")
        assert len(victims) == 1
        os.kill(victims[0], signal.SIGKILL)
        assert wait_until(lambda: "actor a1 exited with -9: restarting" in open(log).read(), 30)
        assert wait_until(lambda: open(log).read().count("actor/a1 joined") >= 2, 60)
        assert len(_children_with(f"--run {run} --id a1 .*--seed 10301045( |$)")) == 1
        _assert_stops(proc, signal.SIGINT, run, log)


def test_live_rerun_logging_in_debug_mode(tmp_path):
    cfg = preset("tiny")
    rrd = str(tmp_path / "live.rrd")
    run_debug(cfg, 1, str(tmp_path / "run"), progress=False, quiet=True, rerun=rrd)
    rerun_bin = os.path.join(os.path.dirname(sys.executable), "rerun")
    proc = subprocess.run([rerun_bin, "rrd", "verify", rrd], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert os.path.getsize(rrd) > 10_000  # the map, paths, views and curves are in it


def test_a_new_run_never_overwrites_an_old_one(tmp_path, cli):
    (tmp_path / "metrics.jsonl").write_text('{"stage": "rnet"}\n')
    proc = cli("train", "--preset", "tiny", "--out", tmp_path, "--mode", "debug")
    assert proc.returncode != 0 and "already holds a run" in proc.stderr
    assert (tmp_path / "metrics.jsonl").read_text() == '{"stage": "rnet"}\n'


def test_an_entirely_stale_batch_is_skipped(tmp_path):
    cfg = preset("tiny")
    cfg.ppo.max_policy_lag = 1
    core = LearnerCore(cfg, "r", str(tmp_path), log=lambda s: None)
    core.stage, core.versions["explore"] = "explore", 5
    core.episodes = [_episode([2] * 6) for _ in range(cfg.ppo.episodes_per_batch)]
    assert core.step() == []
    assert core.versions["explore"] == 5 and core.counters["batches_all_stale"] == 1 and not core.episodes


def test_stage_throughput_from_metrics_rows():
    from selfnav.runtime.bench_system import stage_sps

    rows = [{"stage": "rnet", "env_steps": 1000, "time": 10.0},
            {"stage": "explore", "env_steps": 1600, "time": 12.0}, {"stage": "explore", "env_steps": 2200, "time": 13.0},
            {"stage": "navigate", "env_steps": 2700, "time": 15.0}, {"stage": "navigate", "env_steps": 3200, "time": 18.0}]
    # explore: 1200 steps in 3 s after the rnet row; navigate: 1000 steps in 5 s after the last explore row
    assert stage_sps(rows) == {"explore": {"updates": 2, "env_steps": 1200, "steps_per_s": 400.0},
                               "navigate": {"updates": 2, "env_steps": 1000, "steps_per_s": 200.0}}


def test_the_env_alone_benchmark_names_a_loop_that_died_at_once():
    """A loop process that dies (here: a house file that does not exist) fails `env_and_g_sps` with its exit code
    as soon as it is seen (before: an empty-queue error after waiting 600 s for a result that never came)."""
    from selfnav.runtime.bench_system import env_and_g_sps

    with pytest.raises(RuntimeError, match=r"0 of 2 loop processes reported; exit codes \[1(, 1)?\]"):
        env_and_g_sps("tiny", "no_such_house.json", procs=2, steps=1, with_g=False)


def test_two_actors_over_zenoh_stopped_by_sigterm_then_sigkilled_resume_to_the_end(tmp_path):
    """`selfnav train --actors 2` over Zenoh on loopback, stopped twice and finished by `--resume`: SIGTERM to the
    launcher after the second exploration update (it stops learner and actors, exits 130 and leaves a checkpoint);
    then, resumed, the whole process group (launcher, learner, actors) SIGKILLed after one more update, as a crashed
    machine would be; the second `--resume` finishes the run with both actors."""
    import signal

    out = str(tmp_path / "run")
    log = os.path.join(out, "log.txt")
    run = f"sigkill{os.getpid()}"
    args = [sys.executable, "-m", "selfnav", "train", "--preset", "tiny", "--house", "1", "--out", out, "--run", run,
            "--actors", "2", "--no-progress", "--set", "stages.explore_updates=8", "--set", "runtime.checkpoint_every=1"]
    # each launch in a session of its own, so that the cleanup below can kill its whole group whichever one failed
    proc = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        assert wait_until(lambda: len(_explored(out)) >= 2, 240)
        _assert_stops(proc, signal.SIGTERM, run, log)
        assert "SIGTERM: stopping learner and actors" in open(log).read()
        stopped_at = len(_explored(out))
        proc = subprocess.Popen(args + ["--resume"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                start_new_session=True)
        assert wait_until(lambda: len(_explored(out)) > stopped_at, 240)
        # a row the checkpoint does not cover, and a torn checkpoint write, as a kill at the wrong moment leaves
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
        for pid in _processes_of(run):
            os.kill(pid, signal.SIGKILL)
    ck = torch.load(os.path.join(out, "checkpoints", "latest.pt"), weights_only=True)
    assert ck["stage"] == "explore" and ck["counters"]["updates_explore"] < 8  # killed before the end, as planned
    rows_before = _rows(out)
    with open(os.path.join(out, "metrics.jsonl"), "a") as f:
        f.write(json.dumps({"stage": "explore", "update": ck["counters"]["updates_explore"] + 1}) + "\n")
    open(os.path.join(out, "checkpoints", ".tmp-abc123latest.pt"), "wb").write(b"half a checkpoint")
    r = subprocess.run(args + ["--resume"], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]
    last = open(log).read().split("resumed from")[-1]
    assert f"stage {ck['stage']}" in last.splitlines()[0]
    assert "actor/a0 joined" in last and "actor/a1 joined" in last and "stage navigate -> done" in last
    rows = _rows(out)
    assert rows[:ck["metrics_rows"]] == rows_before[:ck["metrics_rows"]]  # kept as they were
    for stage in ("explore", "navigate"):
        ups = [r["update"] for r in rows if r["stage"] == stage]
        assert ups == sorted(set(ups)) and ups[0] == 1  # strictly increasing: no update counted twice
    assert _explored(out) == list(range(1, 9))
    assert rows[-1]["stage"] == "navigate"
    orphaned = [json.loads(line) for line in open(os.path.join(out, "metrics.orphaned.jsonl"))]
    assert len(orphaned) == len(rows_before) + 1 - ck["metrics_rows"] >= 1  # moved aside, not lost
    assert not _temporary_files(out)
    for name in os.listdir(os.path.join(out, "checkpoints")):
        torch.load(os.path.join(out, "checkpoints", name), weights_only=True)  # no pickled code needed


def test_a_navigator_that_attends_to_its_recent_views_trains_and_is_evaluated(tmp_path):
    """policy.recent_views: g(x_t) goes on the wire, the batch holds each step's step index for the window, and the
    evaluation's agent keeps its own last views; the exploration policy is the paper's."""
    from selfnav.evaluation.agents import PolicyAgent
    from selfnav.evaluation.run_eval import evaluate

    cfg = preset("tiny")
    cfg.policy.recent_views = 3
    core = run_debug(cfg, 1, str(tmp_path / "run"), n_actors=1, progress=False, quiet=True)
    assert core.stage == "done" and core.models["navigate"].recent_views == 3
    assert core.models["explore"].recent_views == 0 and core.models["navigate"].g_dim == 0
    agent = PolicyAgent.from_run(str(tmp_path / "run"))
    res = evaluate(agent, agent.cfg, 1, str(tmp_path / "evalset.npz"), quiet=True)
    assert res["n_goals"] == cfg.stages.eval_goals and 0 <= res["spl"] <= 1
    assert 0 < len(agent.step.recent[0]) <= 3  # the navigator's own last views, kept between its steps
