import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import selfnav.sim  # noqa: F401  (registers selfnav/House-v0)


def test_check_env_passes():
    env = gym.make("selfnav/House-v0", house=2, width=64, height=48, max_steps=50)
    check_env(env.unwrapped, skip_render_check=False)
    env.close()


def _rollout(seed, actions, **kw):
    env = gym.make("selfnav/House-v0", house=seed, **kw)
    obs, _ = env.reset(seed=123)
    frames = [obs.tobytes()]
    for a in actions:
        obs, r, term, trunc, info = env.step(a)
        assert r == 0.0 and not term
        frames.append(obs.tobytes())
    env.close()
    return frames


def test_frames_are_byte_identical_across_builds():
    acts = list(np.random.default_rng(0).integers(0, 3, 60))
    assert _rollout(4, acts) == _rollout(4, acts)


def test_observation_space_and_sizes():
    env = gym.make("selfnav/House-v0", house=1)
    obs, info = env.reset()
    assert obs.shape == (120, 160, 3) and obs.dtype == np.uint8
    assert env.action_space.n == 3
    assert set(info) >= {"pose", "floor", "room", "collided"}
    env.close()
    small = gym.make("selfnav/House-v0", house=1, width=64, height=64, forward_step=0.25, turn_deg=15)
    obs, info = small.reset()
    assert obs.shape == (64, 64, 3)
    x0 = info["pose"][0]
    _, _, _, _, info = small.step(0)
    assert info["pose"][0] - x0 == pytest.approx(0.25)
    _, _, _, _, info = small.step(1)
    assert info["pose"][3] == pytest.approx(np.radians(15))
    small.close()


def test_invalid_action_raises_clearly():
    env = gym.make("selfnav/House-v0", house=1, width=32, height=32)
    env.reset()
    with pytest.raises(ValueError, match="invalid action 3"):
        env.unwrapped.step(3)
    env.close()


def test_truncation_and_ground_truth_api():
    env = gym.make("selfnav/House-v0", house=1, width=32, height=32, max_steps=5)
    env.reset()
    for k in range(5):
        _, _, _, trunc, _ = env.step(1)
    assert trunc
    base = env.unwrapped
    goals = base.sample_goal_states(np.random.default_rng(0), 3)
    for state, yaw in goals:
        assert np.isfinite(base.geodesic_to(state))
        view = base.render_view(state, yaw)
        assert view.shape == (32, 32, 3)
    env.close()
