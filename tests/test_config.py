import json

import pytest

from selfnav.agent.config import PRESETS, Config, preset


def test_presets_valid_and_round_trip():
    for name in PRESETS:
        cfg = preset(name)
        assert Config.from_dict(json.loads(cfg.to_json())) == cfg
    p = preset("paper")
    assert (p.env.width, p.env.height, p.rnet.k, p.rnet.batch, p.rnet.lr) == (160, 120, 5, 128, 0.1)
    assert (p.ppo.clip, p.ppo.entropy_coef, p.ppo.epochs, p.ppo.episodes_per_batch, p.ppo.lr) == (0.1, 0.01, 4, 16,
                                                                                                     1e-4)


def test_invalid_config_lists_every_problem():
    d = preset("tiny").to_dict()
    d["memory"]["tau"] = 2.0
    d["env"]["n_floors"] = 3
    with pytest.raises(ValueError) as e:
        Config.from_dict(d)
    assert "memory.tau" in str(e.value) and "env.n_floors" in str(e.value)
    d = preset("tiny").to_dict()
    d["ppo"]["bogus"] = 1
    with pytest.raises(ValueError, match="unknown field"):
        Config.from_dict(d)
    with pytest.raises(ValueError, match="unknown preset"):
        preset("huge")
