import json

import pytest
import torch

from selfnav.agent.config import PRESETS, Config, apply_overrides, preset


def test_presets_valid_and_round_trip():
    for name in PRESETS:
        cfg = preset(name)
        assert Config.from_dict(json.loads(cfg.to_json())) == cfg
    p = preset("paper")
    assert (p.env.width, p.env.height, p.rnet.k, p.rnet.batch, p.rnet.lr) == (160, 120, 5, 128, 0.1)
    assert p.rnet.lr_schedule == "constant" and preset("cpu").rnet.lr_schedule == "cosine"  # the paper's rate is fixed
    assert (p.ppo.clip, p.ppo.entropy_coef, p.ppo.epochs, p.ppo.episodes_per_batch, p.ppo.lr) == (0.1, 0.01, 4, 16,
                                                                                                     1e-4)
    assert p.ppo.for_stage("navigate") == p.ppo  # the paper: one lr and one clip for both stages


def test_invalid_config_lists_every_problem():
    d = preset("tiny").to_dict()
    d["memory"]["tau"] = 2.0
    d["env"]["n_floors"] = 3
    with pytest.raises(ValueError) as e:
        Config.from_dict(d)
    assert "memory.tau" in str(e.value) and "env.n_floors" in str(e.value)
    d = preset("tiny").to_dict()
    d["policy"]["recent_views"] = -1
    with pytest.raises(ValueError, match=r"policy.recent_views must be in 0..policy.max_age \(40\), got -1"):
        Config.from_dict(d)
    d = preset("tiny").to_dict()
    d["policy"]["waypoint_ahead"] = -2
    with pytest.raises(ValueError, match=r"policy.waypoint_ahead must be >= 0 .*got -2"):
        Config.from_dict(d)
    d = preset("tiny").to_dict()
    d["memory"]["reach_steps"] = 0
    with pytest.raises(ValueError, match="memory.reach_steps must be at least 1, got 0"):
        Config.from_dict(d)
    d = preset("tiny").to_dict()
    d["env"]["hfov_deg"] = 180
    with pytest.raises(ValueError, match=r"env.hfov_deg must be in \[10, 170\] degrees, got 180"):
        Config.from_dict(d)
    d = preset("tiny").to_dict()
    d["ppo"]["bogus"] = 1
    with pytest.raises(ValueError, match="unknown field"):
        Config.from_dict(d)
    with pytest.raises(ValueError, match="unknown preset"):
        preset("huge")


def test_overrides_from_the_environment_come_before_set(monkeypatch):
    """SELFNAV_SET (compose's SET) holds space-separated items applied before --set: a --set of the same field wins."""
    import argparse

    from selfnav.cli.common import cfg_args, config_of

    p = argparse.ArgumentParser()
    cfg_args(p)
    monkeypatch.setenv("SELFNAV_SET", "stages.explore_updates=7 runtime.checkpoint_every=3")
    cfg = config_of(p.parse_args(["--preset", "tiny", "--set", "stages.explore_updates=9"]))
    assert cfg.stages.explore_updates == 9 and cfg.runtime.checkpoint_every == 3
    monkeypatch.setenv("SELFNAV_SET", " ")  # compose's blank default
    assert config_of(p.parse_args(["--preset", "tiny"])) == preset("tiny")
    monkeypatch.setenv("SELFNAV_SET", "stages.nonsense=1")
    with pytest.raises(SystemExit, match="invalid configuration: 'stages.nonsense=1': expected SECTION.FIELD=VALUE"):
        config_of(p.parse_args(["--preset", "tiny"]))


def test_actor_seed_auto_draws_a_fresh_seed_and_a_bad_one_is_named():
    from selfnav.cli.common import actor_seed_arg

    assert actor_seed_arg("17") == 17
    seeds = {actor_seed_arg("auto") for _ in range(20)}
    assert len(seeds) > 15 and all(0 <= s < 2**31 for s in seeds)
    with pytest.raises(SystemExit, match="--seed must be an integer or 'auto', got 'x1'"):
        actor_seed_arg("x1")


def test_the_navigation_stage_takes_its_own_lr_clip_epochs_and_gamma_where_set(tmp_path):
    from selfnav.learner.core import LearnerCore

    cfg = preset("tiny")
    assert cfg.ppo.for_stage("navigate").epochs == cfg.ppo.epochs  # unset: the shared value, as the paper
    cfg.ppo.lr, cfg.ppo.clip, cfg.ppo.navigate_lr, cfg.ppo.navigate_clip = 1e-4, 0.1, 3e-4, 0.2
    cfg.ppo.epochs, cfg.ppo.navigate_epochs = 4, 8
    cfg.ppo.gamma, cfg.ppo.navigate_gamma = 0.99, 0.9
    explore, navigate = cfg.ppo.for_stage("explore"), cfg.ppo.for_stage("navigate")
    assert (explore.lr, explore.clip, explore.epochs, explore.gamma) == (1e-4, 0.1, 4, 0.99)
    assert (navigate.lr, navigate.clip, navigate.epochs, navigate.gamma) == (3e-4, 0.2, 8, 0.9)
    cfg.ppo.warmup_steps = 1  # the optimisers' lr is the full lr from the first step
    core = LearnerCore(cfg, "r", str(tmp_path), log=lambda s: None)
    assert [core.opt[n][0].param_groups[0]["lr"] for n in ("explore", "navigate")] == [1e-4, 3e-4]
    d = cfg.to_dict()
    d["ppo"]["navigate_clip"], d["ppo"]["navigate_lr"] = 1.5, -1
    with pytest.raises(ValueError) as e:
        Config.from_dict(d)
    assert "ppo.navigate_clip must be in (0, 1), got 1.5" in str(e.value)
    assert "ppo.navigate_lr must be at least 0, got -1" in str(e.value)
    d = cfg.to_dict()
    d["ppo"]["navigate_gamma"] = 0
    with pytest.raises(ValueError, match=r"ppo.navigate_gamma must be in \(0, 1\], got 0"):
        Config.from_dict(d)
    d = cfg.to_dict()
    d["ppo"]["navigate_epochs"] = 0
    with pytest.raises(ValueError, match="ppo.navigate_epochs must be a whole number at least 1, got 0"):
        Config.from_dict(d)
    d = cfg.to_dict()
    d["ppo"]["hindsight_coef"], d["ppo"]["hindsight_horizon"] = -0.5, 0
    with pytest.raises(ValueError, match=r"ppo.hindsight_coef must be at least 0 and ppo.hindsight_horizon at least "
                                         r"1, got -0.5, 0"):
        Config.from_dict(d)
    d["ppo"]["hindsight_coef"], d["ppo"]["hindsight_horizon"], d["ppo"]["explorer_kl_coef"] = 0.0, 30, -1
    with pytest.raises(ValueError, match="ppo.explorer_kl_coef must be at least 0, got -1"):
        Config.from_dict(d)
    d = cfg.to_dict()
    d["ppo"]["distance_coef"] = -0.1
    with pytest.raises(ValueError, match="ppo.distance_coef must be at least 0, got -0.1"):
        Config.from_dict(d)
    d = cfg.to_dict()
    d["memory"]["dense_rule"] = "signed"
    with pytest.raises(ValueError, match="memory.dense_rule must be one of minima, progress, got 'signed'"):
        Config.from_dict(d)
    d = cfg.to_dict()
    d["rnet"]["lr_schedule"] = "step"
    with pytest.raises(ValueError, match="rnet.lr_schedule must be 'constant' or 'cosine', got 'step'"):
        Config.from_dict(d)


def test_a_list_field_takes_json_or_commas():
    """stages.navigate_rewards=a,b is the list [a, b], as its JSON form is (not the string's characters)."""
    cfg = preset("cpu")
    for form in ('oracle_goal,oracle_progress', '["oracle_goal", "oracle_progress"]', 'oracle_goal, oracle_progress'):
        got = apply_overrides(cfg, [f"stages.navigate_rewards={form}"]).stages.navigate_rewards
        assert tuple(got) == ("oracle_goal", "oracle_progress"), form
    assert tuple(apply_overrides(cfg, ["policy.cnn_kernels=5,5,3"]).policy.cnn_kernels) == (5, 5, 3)  # numbers
    assert tuple(apply_overrides(cfg, ["stages.navigate_rewards=sparse_nav"]).stages.navigate_rewards) == \
        ("sparse_nav",)
    with pytest.raises(ValueError, match="oracle_gaol"):  # a misspelt source is named
        apply_overrides(cfg, ["stages.navigate_rewards=oracle_gaol,oracle_progress"])


def test_train_goals_take_one_index_or_many_and_name_a_bad_one():
    cfg = apply_overrides(preset("cpu"), ["stages.nav_goals=evalset"])
    assert apply_overrides(cfg, ["stages.train_goals=2"]).stages.train_goals == (2,)  # one number: a list of one
    assert apply_overrides(cfg, ["stages.train_goals=2,5"]).stages.train_goals == (2, 5)
    with pytest.raises(ValueError, match=r"eval set's 100 goals, got \[100\]"):
        apply_overrides(cfg, ["stages.train_goals=100"])
    with pytest.raises(ValueError, match="needs stages.nav_goals=evalset"):
        apply_overrides(preset("cpu"), ["stages.train_goals=2"])


def test_nav_goals_take_memory_walked_or_evalset_and_name_a_bad_one():
    for goals in ("memory", "walked", "evalset"):
        assert apply_overrides(preset("cpu"), [f"stages.nav_goals={goals}"]).stages.nav_goals == goals
    with pytest.raises(ValueError, match="must be memory, walked or evalset, got 'walkd'"):
        apply_overrides(preset("cpu"), ["stages.nav_goals=walkd"])


@pytest.mark.parametrize("nav_init", ["cnn", "explore", "checkpoint"])
def test_the_navigation_stage_starts_from_the_explorer_as_nav_init_says(tmp_path, nav_init):
    from selfnav.learner.core import LearnerCore

    cfg = preset("tiny")
    cfg.stages.nav_init = nav_init
    base = LearnerCore(cfg, "r", str(tmp_path / "base"), log=lambda s: None)
    base.versions.update(rnet=0, explore=3)
    base.save_checkpoint()
    path = str(tmp_path / "base" / "checkpoints" / "latest.pt")
    logs = []
    core = LearnerCore(cfg, "r", str(tmp_path / "nav"), seed=1, log=logs.append)
    if nav_init == "checkpoint":  # its navigation policy, once the checkpoint holds one; a run without one stops at once
        from selfnav.runtime.runs import _learner_core

        with pytest.raises(ValueError, match="nav_init=checkpoint needs --init-from a checkpoint that holds a nav"):
            _learner_core(cfg, str(tmp_path / "fresh"), "r", 0, False, lambda s: None)
        with pytest.raises(ValueError, match="nav_init=checkpoint needs --init-from a checkpoint that holds a nav"):
            core.init_from(path, "navigate")
        base.versions["navigate"] = 0
        base.save_checkpoint()
    core.init_from(path, "navigate")
    nav, exp, pre = core.models["navigate"], core.models["explore"], base.models["navigate"]
    assert torch.equal(nav.cnn.net[0].weight, (pre if nav_init == "checkpoint" else exp).cnn.net[0].weight)
    assert torch.equal(nav.pi.weight, exp.pi.weight) == (nav_init == "explore")
    assert torch.equal(nav.body[0].weight if hasattr(nav, "body") else nav.c_in.weight,
                       pre.body[0].weight if hasattr(pre, "body") else pre.c_in.weight) == (nav_init == "checkpoint")
    assert any(("as the --init-from checkpoint's" if nav_init == "checkpoint"
                else "starts with the exploration policy's cnn") in m for m in logs)
    assert core.stage == "navigate" and core.versions["navigate"] == 0
    d = cfg.to_dict()
    d["stages"]["nav_init"] = "all"
    with pytest.raises(ValueError, match="stages.nav_init must be cnn, explore or checkpoint, got 'all'"):
        Config.from_dict(d)


def test_bench_system_applies_set_items_everywhere_and_names_a_bad_one(cli):
    """`bench system --set` names a bad item before any process starts; a good one reaches the config of the loops
    in this process and the command lines of the actor processes, ahead of the benchmark's own walk settings."""
    from selfnav.runtime.bench_system import _walk_cfg_args, bench_config

    r = cli("bench", "system", "--preset", "tiny", "--set", "env.nope=1")
    assert r.returncode == 1 and "bench system: invalid configuration: 'env.nope=1'" in r.stderr
    assert bench_config("tiny", ["env.hfov_deg=120"]).env.hfov_deg == 120 and bench_config("tiny").env.hfov_deg == 90
    argv = _walk_cfg_args("tiny", "3", ["env.hfov_deg=120"])
    assert argv[:6] == ["--preset", "tiny", "--house", "3", "--set", "env.hfov_deg=120"]
    assert argv[6:] == ["--set", "rnet.walk_len=1000000", "--set", "rnet.n_walks=1000"]
