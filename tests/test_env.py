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


EGL_SCRIPT = """
import json, sys
import numpy as np
from selfnav.agent.config import apply_overrides, preset
from selfnav.sim.env import make_env
views = {}
for r in ("tiny", "egl"):
    e = make_env(2, apply_overrides(preset("cpu"), [f"env.renderer={r}"]), max_steps=100)
    o, _ = e.reset(seed=0)
    seq = [o] + [e.step(a)[0] for a in (0, 0, 1, 0, 2, 0)]
    views[r] = np.stack(seq).astype(float)
    e.close()
t, g = views["tiny"], views["egl"]
print("RESULT " + json.dumps({"shape": list(g.shape[1:]), "mad": float(np.abs(t - g).mean()),
                              "corr": float(np.corrcoef(t.ravel(), g.ravel())[0, 1]), "std": float(g.std())}))
"""


def test_the_egl_renderer_draws_the_same_scenes():
    """env.renderer=egl (GPU hosts) renders the house TinyRenderer renders: same size, close pixels. In a child
    process: a crash of the GL stack fails this test, not the suite. (Meshes go to the EGL plugin as OBJ files: it
    crashed on meshes given as arrays.)"""
    import json
    import subprocess
    import sys

    r = subprocess.run([sys.executable, "-c", EGL_SCRIPT], capture_output=True, text=True, timeout=300)
    if "EGL renderer plugin could not be loaded" in r.stderr:
        pytest.skip("no EGL on this host")
    assert r.returncode == 0, r.stderr[-2000:]
    res = json.loads(next(line for line in r.stdout.splitlines() if line.startswith("RESULT "))[7:])
    assert res["shape"] == [64, 64, 3]
    assert res["std"] > 10  # a scene, not a blank frame
    assert res["corr"] > 0.8 and res["mad"] < 25, res  # measured: 12.0 mean absolute difference of 0-255 values


def test_an_unknown_renderer_is_refused():
    from selfnav.agent.config import apply_overrides, preset

    with pytest.raises(ValueError, match="env.renderer must be 'tiny' or 'egl', got 'vulkan'"):
        apply_overrides(preset("tiny"), ["env.renderer=vulkan"])


def test_the_camera_never_stands_right_over_a_mesh_vertex(monkeypatch):
    """TinyRenderer takes seconds (minutes at 120 degrees) for a view whose eye is right over a vertex: house 2's
    floor has one at (5.8, 4.9), where session 53's explorer stalled. The camera steps back 1 mm there, and only
    there."""
    import math

    from selfnav.agent.config import preset
    from selfnav.sim import world as world_mod
    from selfnav.sim.env import make_env
    from selfnav.sim.geometry import AgentState

    env = make_env(2, preset("cpu"), 10).unwrapped
    vertices = np.array([v[:2] for m in world_mod.house_meshes(env.world.spec).values() for v in m.v])
    eyes = []
    view = world_mod.p.computeViewMatrix
    monkeypatch.setattr(world_mod.p, "computeViewMatrix", lambda eye, *a, **k: eyes.append(eye) or view(eye, *a, **k))
    poses = ((5.8, 4.9, -math.pi), (5.8 + 1e-9, 4.9, math.pi / 2), (3.3, 2.1, 0.7))
    nearest = [np.hypot(*(vertices - (x, y)).T).min() for x, y, _ in poses]
    assert nearest[0] < 1e-9 and nearest[1] < 1e-8 and nearest[2] > 0.01  # two right over a vertex, one clear of all
    try:
        for x, y, yaw in poses:
            env.render_view(AgentState(x, y, 0), yaw)
    finally:
        env.close()
    clear = [np.hypot(*(vertices - e[:2]).T).min() for e in eyes]
    assert min(clear) >= world_mod.VERTEX_CLEARANCE, clear
    assert eyes[0][:2] == pytest.approx((5.8 + world_mod.EYE_NUDGE, 4.9), abs=1e-12)  # 1 mm behind, facing -x
    assert eyes[1][:2] == pytest.approx((5.8, 4.9 - world_mod.EYE_NUDGE), abs=1e-8)  # facing +y
    assert eyes[2][:2] == (3.3, 2.1)  # nowhere near a vertex: exactly the body's position
