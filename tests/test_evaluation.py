import math

import numpy as np
import pytest

from selfnav.evaluation.episodes import explore_episode, navigation_eval, pursue_goal
from selfnav.evaluation.metrics import breakdown, paired_ratio_se, spl, success_rate
from selfnav.sim.evalset import EvalSet, make_eval_set
from selfnav.sim.geometry import AgentState


def test_spl_and_success_hand_made():
    # goal 1: reached on the shortest path (1.0); goal 2: reached walking twice as far (0.5); goal 3: failed
    s, l, d = [True, True, False], [4.0, 3.0, 5.0], [4.0, 6.0, 1.0]
    assert success_rate(s) == pytest.approx(2 / 3)
    assert spl(s, l, d) == pytest.approx((1.0 + 0.5 + 0.0) / 3)
    assert spl([True], [0.0], [0.0]) == 1.0  # already there
    assert spl([True], [5.0], [3.0]) == 1.0  # d < l (the grid overestimates l slightly) is capped at 1


def test_breakdown_by_distance():
    rows = breakdown([True, False, True, True], [1.0, 3.0, 6.0, 30.0], [1.0, 0.0, 12.0, 30.0])
    counts = [r["count"] for r in rows]
    assert counts == [1, 1, 1, 0, 0, 1]
    assert rows[0]["success"] == 1.0 and rows[1]["success"] == 0.0 and rows[2]["spl"] == pytest.approx(0.5)
    assert rows[3]["success"] is None and rows[-1]["to_m"] is None


class OracleAgent:
    """A scripted agent that walks the true geodesic field to its goal (it cheats: a test fixture only)."""

    def __init__(self, env):
        self.env = env.unwrapped

    def reset(self):
        pass

    def act(self, obs, t, goal_view=None):
        if goal_view is None:
            return 1  # explore by spinning in place
        geo, goal = self.env.geometry, self.goal
        field = geo.distance_field(geo.state_node(goal))
        best, best_a = math.inf, 1
        for a, turn in ((0, 0.0), (1, self.env.turn), (2, -self.env.turn)):
            yaw = self.env.yaw + turn
            s, _ = geo.move(self.env.state, self.env.forward_step * math.cos(yaw), self.env.forward_step * math.sin(yaw))
            n = geo.state_node(s)
            d = field[n] if n is not None else math.inf
            if d < best - 1e-9:
                best, best_a = d, a
        return best_a


class Stuck:
    def reset(self):
        pass

    def act(self, obs, t, goal_view=None):
        return 1


@pytest.fixture(scope="module")
def env():
    import gymnasium as gym

    import selfnav.sim  # noqa: F401  (registers selfnav/House-v0)

    e = gym.make("selfnav/House-v0", house=1, width=32, height=32, forward_step=0.5, turn_deg=30, max_steps=10**6)
    yield e
    e.close()


def test_goal_switching_protocol(env, tmp_path):
    es = make_eval_set(env, 1, n=4, seed=3)
    es.save(str(tmp_path / "es.npz"))
    es = EvalSet.load(str(tmp_path / "es.npz"))
    oracle = OracleAgent(env)
    res = navigation_eval(env, _Switching(oracle, es), es, explore_steps=3, nav_steps=400)
    assert res["n_goals"] == 4 and res["success"] == 1.0 and res["episodes"] == 1
    # the oracle walks the grid's shortest paths (which the grid's own estimate l_i slightly overstates), so each
    # goal's s_i l_i / max(l_i, d_i) is exactly 1
    assert res["spl"] == 1.0 and all(g["walked_m"] <= g["shortest_m"] for g in res["goals"])
    stuck = navigation_eval(env, Stuck(), es, explore_steps=3, nav_steps=10)
    assert stuck["n_goals"] == 4 and stuck["episodes"] == 4  # each failed goal ends its episode's budget
    assert stuck["success"] == sum(r["shortest_m"] <= 1.0 for r in stuck["goals"]) / 4


def test_wrong_goals_show_each_goal_the_view_half_the_set_away(env):
    """eval --wrong-goals, the control for goal use (`EvalSet.with_wrong_views`): goal g of N is shown goal
    (g + N // 2) mod N's view, while success is still measured at goal g. The oracle walks to whatever view it is
    shown, so with the wrong views it arrives at the wrong goals, and its successes are those where it passed within
    1 m of the true one."""
    es = make_eval_set(env, 1, n=4, seed=3)
    acted = lambda res: [r["goal"] for r in res["goals"] if r["steps"] > 0]  # noqa: E731 (a goal given where
    seen = _Switching(OracleAgent(env), es)  # the agent stands is reached without a step, so no view is shown)
    right = navigation_eval(env, seen, es, explore_steps=3, nav_steps=400)
    assert seen.shown == acted(right) and len(seen.shown) >= 3 and right["success"] == 1.0
    seen = _Switching(OracleAgent(env), es)  # it names each view it is shown by its index in the true set
    wrong_set = es.with_wrong_views()
    assert wrong_set.states == es.states and np.array_equal(wrong_set.start_distance, es.start_distance)
    wrong = navigation_eval(env, seen, wrong_set, explore_steps=3, nav_steps=400)
    assert seen.shown == [(g + 2) % 4 for g in acted(wrong)] and len(seen.shown) >= 3
    assert [r["goal"] for r in wrong["goals"]] == [0, 1, 2, 3]
    assert wrong["success"] < 1.0 and wrong["spl"] < right["spl"]
    with pytest.raises(ValueError, match="at least 2 goals, not 1"):
        es.head(1).with_wrong_views()


def test_pursue_goal_stops_on_arrival_or_at_its_step_budget(env):
    base = env.unwrapped
    es = make_eval_set(env, 1, n=3, seed=3)
    far = next(k for k in range(len(es)) if es.start_distance[k] > 3.0)
    oracle = OracleAgent(env)
    oracle.goal = es.states[far]
    obs, _ = env.reset(seed=0)
    steps = []
    obs, t, trial = pursue_goal(env, oracle, obs, 5, es.states[far], es.views[far], 400,
                                on_step=lambda t, o, a: steps.append(t))
    assert trial["success"] and trial["shortest_m"] == es.start_distance[far]
    assert t == 5 + trial["steps"] and steps == list(range(6, t + 1))  # one report per step, t counted on
    assert base.geometry.geodesic(base.state, es.states[far]) <= 1.0 and trial["walked_m"] > 0
    obs, _ = env.reset(seed=0)
    obs, t, trial = pursue_goal(env, Stuck(), obs, 0, es.states[far], es.views[far], 7)
    assert not trial["success"] and trial["steps"] == 7 and t == 7 and trial["walked_m"] == 0.0
    here = base.state  # a goal where the agent stands is reached at once, with no step
    obs, t, trial = pursue_goal(env, Stuck(), obs, t, here, es.views[far], 7)
    assert trial == {"success": True, "shortest_m": 0.0, "walked_m": 0.0, "steps": 0} and t == 7


class _Switching:
    """Feeds the oracle the goal whose view it is shown."""

    def __init__(self, oracle, es):
        self.oracle, self.es = oracle, es
        self.shown = []  # the index of each goal view shown, once per change

    def reset(self):
        pass

    def act(self, obs, t, goal_view=None):
        if goal_view is not None:
            i = next(k for k, v in enumerate(self.es.views) if np.array_equal(v, goal_view))
            self.oracle.goal = self.es.states[i]
            if not self.shown or self.shown[-1] != i:
                self.shown.append(i)
        return self.oracle.act(obs, t, goal_view)


def test_coverage_of_spinning_agent_is_one_cell(env):
    cov, path = explore_episode(env, Stuck(), 12)
    assert cov == 1.0 and len(set(path)) == 1


def test_corrupt_eval_set_rejected(tmp_path):
    p = tmp_path / "bad.npz"
    p.write_bytes(b"not a zip")
    with pytest.raises(ValueError, match="not a selfnav eval set"):
        EvalSet.load(str(p))


def test_sptm_graph_and_locomotion_pairs():
    from selfnav.evaluation.sptm import build_graph, locomotion_pairs

    probs = np.full((6, 6), 0.1)
    probs[0, 5] = probs[5, 0] = 0.99  # a loop closure between the first and last frame
    probs[1, 4] = 0.99  # one-sided: R must agree both ways
    g = build_graph(probs, shortcut=0.95, min_gap=3).toarray()
    assert g[0, 1] and g[1, 0] and g[4, 5]  # temporal edges
    assert g[0, 5] and g[5, 0] and not g[1, 4]
    p = locomotion_pairs(np.array([0, 1, 2, 0, 1, 2, 0, 1, 2, 0]), k_max=3, n=50, rng=np.random.default_rng(0))
    assert ((p[:, 1] - p[:, 0] >= 1) & (p[:, 1] - p[:, 0] <= 3)).all()
    assert (p[:, 2] == np.array([0, 1, 2, 0, 1, 2, 0, 1, 2, 0])[p[:, 0]]).all()


def test_sptm_samples_its_action_from_the_locomotion_distribution():
    import torch

    from selfnav.agent.nets import ReachabilityNet
    from selfnav.evaluation.sptm import LocomotionNet, SPTMAgent

    torch.manual_seed(0)
    agent = SPTMAgent(ReachabilityNet(0.125, 16), LocomotionNet(32, 32), seed=0)
    rng = np.random.default_rng(0)
    frames = rng.integers(0, 255, (21, 32, 32, 3), dtype=np.uint8)
    for t in range(20):  # the random exploration that builds the graph
        agent.act(frames[t], t)
    agent.loco = lambda x, w: torch.tensor([[2.0, 0.0, 0.0]])  # forward with probability e^2 / (e^2 + 2) = 0.79
    acts = np.array([agent.act(frames[20], 20 + t, goal_view=frames[3]) for t in range(400)])
    assert 0.72 < (acts == 0).mean() < 0.86 and set(acts) == {0, 1, 2}


def test_paired_ratio_se_by_hand():
    # a proportional to b: the ratio is exact and has no error
    assert paired_ratio_se([2.0, 4.0, 6.0], [1.0, 2.0, 3.0]) == pytest.approx((2.0, 0.0))
    # b constant: the error is a's standard error over b
    r, se = paired_ratio_se([1.0, 2.0, 3.0], [2.0, 2.0, 2.0])
    assert r == pytest.approx(1.0) and se == pytest.approx(np.std([1, 2, 3], ddof=1) / math.sqrt(3) / 2.0)
    # by hand: a = (1, 3), b = (1, 2): r = 4/3, var_a 2, var_b 0.5, cov 1 -> var = (2 - 8/3 + 8/9) / (2 * 2.25)
    r, se = paired_ratio_se([1.0, 3.0], [1.0, 2.0])
    assert r == pytest.approx(4 / 3) and se == pytest.approx(math.sqrt((2 - 8 / 3 + 8 / 9) / 4.5))
    assert math.isnan(paired_ratio_se([1.0], [2.0])[1])
    with pytest.raises(ValueError, match="equal-length"):
        paired_ratio_se([1.0, 2.0], [1.0])


def test_standard_error_hand_made():
    from selfnav.evaluation.metrics import spl_terms, standard_error

    assert standard_error([1.0, 0.0, 1.0, 0.0]) == pytest.approx(np.std([1, 0, 1, 0], ddof=1) / 2)  # 0.2887
    assert standard_error([0.3]) is None
    assert list(spl_terms([True, True, False], [4.0, 2.0, 3.0], [4.0, 4.0, 1.0])) == [1.0, 0.5, 0.0]


def test_metrics_take_plain_lists_and_edge_cases_by_hand():
    from selfnav.evaluation.metrics import breakdown, seeded_standard_error, spl, spl_terms, success_rate

    assert success_rate([1, 0, 2]) == pytest.approx(2 / 3)  # any non-zero is a success, counted once
    assert np.isnan(success_rate([])) and np.isnan(spl([], [], []))
    # l = 0.5, d = 0.8: 0.5 / 0.8 (a walk shorter than a metre still counts its length); l = d = 0 reached: 1
    assert spl_terms([1, 1, 0], [0.5, 0.0, 3.0], [0.8, 0.0, 3.0]).tolist() == pytest.approx([0.625, 1.0, 0.0])
    rows = breakdown([2, 0, 1], [2.5, 5.0, 2.4999], [2.5, 9.0, 5.0])
    assert [r["count"] for r in rows[:3]] == [1, 1, 1]  # 2.5 opens [2.5, 5), 5.0 opens [5, 7.5)
    assert rows[1]["success"] == 1.0 and rows[1]["spl"] == 1.0 and rows[0]["spl"] == pytest.approx(2.4999 / 5.0)
    assert rows[2]["success"] == 0.0 and rows[3]["count"] == 0 and rows[3]["success"] is None
    assert rows[3]["spl"] is None and [(r["from_m"], r["to_m"]) for r in rows[::5]] == [(0.0, 2.5), (15.0, None)]
    # unpaired seeds pool their items: SE([1..5]) = 0.7071, SE of the seed means [2, 4.5] = 1.25
    assert seeded_standard_error([[1, 2, 3], [4, 5]]) == pytest.approx(np.hypot(np.sqrt(2.5 / 5), 1.25))
    # one item per seed: the items' error is undefined (one mean), the seeds' is SE([1, 3]) = 1
    assert seeded_standard_error([[1], [3]]) == pytest.approx(1.0)
    assert seeded_standard_error([[], []]) is None


def test_eval_of_a_checkpoint_or_greedy_writes_its_own_file_and_uses_its_weights(tmp_path, cli):
    import json
    import os

    import torch

    from selfnav.agent.config import preset
    from selfnav.evaluation.agents import PolicyAgent
    from selfnav.evaluation.run_eval import eval_run
    from selfnav.runtime.runs import run_debug

    run = str(tmp_path / "run")
    run_debug(preset("tiny"), 1, run, progress=False, quiet=True)
    snap = os.path.join(run, "checkpoints", "curve_00000.pt")  # the navigation policy before its first update
    assert os.path.exists(snap)

    def selfnav(*args):
        return cli("eval", run, *args)

    r = selfnav("--checkpoint", snap, "--json")
    assert r.returncode == 0, r.stderr
    saved = json.load(open(os.path.join(run, "eval_curve_00000.json")))
    assert saved["checkpoint"] == snap and json.loads(r.stdout)["spl"] == saved["spl"]
    assert not os.path.exists(os.path.join(run, "eval.json"))  # the final policy's result is not overwritten
    before = PolicyAgent.from_run(run, checkpoint=snap).models["navigate"].state_dict()
    final = PolicyAgent.from_run(run).models["navigate"].state_dict()
    want = torch.load(snap, weights_only=True)["models"]["navigate"]
    assert all(torch.equal(before[k], want[k]) for k in want)
    assert not all(torch.equal(before[k], final[k]) for k in final)  # one update later the weights differ
    r = selfnav("--checkpoint", snap, "--random")
    assert r.returncode != 0 and "--random and --checkpoint exclude each other" in r.stderr
    r = selfnav("--goal-blind", "--random")
    assert r.returncode != 0 and "--random and --goal-blind exclude each other" in r.stderr
    r = selfnav("--goal-blind", "--json")
    assert r.returncode == 0, r.stderr
    saved = json.load(open(os.path.join(run, "eval_goal_blind.json")))
    assert saved["method"] == "goal_blind" and json.loads(r.stdout)["spl"] == saved["spl"]
    r = selfnav("--checkpoint", os.path.join(run, "checkpoints", "nope.pt"))
    assert r.returncode == 2 and "nope.pt" in r.stderr
    with pytest.raises(ValueError, match="--random and --greedy exclude each other"):  # before anything loads
        eval_run(run, random_baseline=True, greedy=True)
    r = selfnav("--greedy", "--json")
    assert r.returncode == 0, r.stderr
    saved = json.load(open(os.path.join(run, "eval_greedy.json")))
    assert saved["greedy"] is True and json.loads(r.stdout)["spl"] == saved["spl"]
    assert json.load(open(os.path.join(run, "eval_goal_blind.json")))["greedy"] is False
    r = selfnav("--wrong-goals", "--random")
    assert r.returncode == 1 and "--random and --wrong-goals exclude each other" in r.stderr
    r = selfnav("--wrong-goals", "--goal-blind")
    assert r.returncode == 1 and "--goal-blind and --wrong-goals exclude each other" in r.stderr
    r = selfnav("--wrong-goals", "--json")
    assert r.returncode == 0, r.stderr
    saved = json.load(open(os.path.join(run, "eval_wrong_goals.json")))
    assert saved["wrong_goals"] is True and json.loads(r.stdout)["spl"] == saved["spl"]
    assert json.load(open(os.path.join(run, "eval_greedy.json")))["wrong_goals"] is False


def _untrained_agents():
    """(make(**kw) -> a PolicyAgent on copies of one untrained tiny model set, 40 random views, a goal view)."""
    import copy

    import numpy as np
    import torch

    from selfnav.agent.config import preset
    from selfnav.agent.models import build_models
    from selfnav.evaluation.agents import PolicyAgent

    cfg = preset("tiny")
    torch.manual_seed(0)  # an untrained policy's logits are small: some inits act alike on 40 shared draws
    models = build_models(cfg)
    views = np.random.default_rng(0).integers(0, 255, (40, cfg.env.height, cfg.env.width, 3), dtype=np.uint8)
    return (lambda **kw: PolicyAgent(copy.deepcopy(models), cfg, **kw)), views, views[-1]


def test_a_goal_blind_agent_navigates_as_its_explorer_does():
    """eval --goal-blind: given a goal, the agent takes the actions its exploration policy takes without one
    (same weights, same draws), and not those of its navigation policy."""
    make, views, goal = _untrained_agents()

    def actions(agent, with_goal):
        agent.reset()
        return [agent.act(v, t, goal if with_goal else None) for t, v in enumerate(views)]

    blind = actions(make(seed=3, goal_blind=True), True)
    assert blind == actions(make(seed=3), False)
    assert blind != actions(make(seed=3), True)


def test_a_greedy_agent_takes_the_most_likely_action_whatever_its_seed():
    """eval --greedy: each action is the argmax of the policy's logits, so agents with other seeds act alike;
    sampling agents with other seeds do not."""
    make, views, goal = _untrained_agents()

    def actions(agent):
        agent.reset()
        return [agent.act(v, t, goal) for t, v in enumerate(views)]

    assert actions(make(seed=1, greedy=True)) == actions(make(seed=2, greedy=True))
    assert actions(make(seed=1)) != actions(make(seed=2))
    agent = make(greedy=True)  # the argmax of the logits it computes
    agent.reset()
    seen = []
    policy = agent.step.policy
    agent.step.policy = lambda *a, **k: seen.append(policy(*a, **k)) or seen[-1]
    got = [agent.act(v, t, goal) for t, v in enumerate(views[:5])]
    assert got == [int(logits[0].argmax()) for logits, _ in seen]


def test_a_waypoint_agent_is_shown_the_next_entry_towards_its_goal():
    """policy.waypoint_ahead: the evaluation agent localises the goal view in its SMB (here, at entry 3) and is
    shown the view k edges along the memory graph's path from where it stands (chain 0 -> 1 -> 2 -> 3): from 0,
    entry 1 (k = 1) or 2 (k = 2); from 2, the goal's own view; without waypoints, always the goal's view."""
    import numpy as np

    make, views, goal = _untrained_agents()
    for ahead, expect in ((0, ["goal", "goal"]), (1, [1, "goal"]), (2, [2, "goal"])):
        agent = make(seed=0)
        agent.cfg = type(agent.cfg).from_dict(agent.cfg.to_dict())
        agent.cfg.policy.waypoint_ahead = ahead
        agent.reset()
        for t, v in enumerate(views[:4]):  # four entries, then the graph is scripted
            agent.act(v, t)
        memory = agent.memory
        memory.size = 4
        memory.obs[:4] = views[10:14]
        memory.graph.out = [{1}, {2}, {3}, set()]
        memory.graph.version += 1
        memory.localise = lambda g: 3
        agent.step.observe = lambda *a, **k: None  # the localisation below stays as scripted
        seen = []
        policy = agent.step.policy
        agent.step.policy = lambda name, obs, t, goals, feats: seen.append(goals[0]) or policy(name, obs, t, goals,
                                                                                               feats)
        for here in (0, 2):
            memory.prev_closest = here
            agent.act(views[20], 20, goal)
        got = ["goal" if g is goal else [k for k in range(4) if np.array_equal(g, views[10 + k])][0] for g in seen]
        assert got == expect


def test_eval_set_records_its_field_of_view_and_a_run_refuses_another(tmp_path):
    """env.hfov_deg reaches the camera (a wider view of the same pose shows a different image), the eval set keeps
    the angle its views were rendered at, and get_eval_set refuses a set whose views are of another angle or size,
    naming both, rather than scoring a run on goal views it never sees. A file written before the field reads as 90."""
    import json

    from selfnav.agent.config import preset
    from selfnav.evaluation.run_eval import get_eval_set
    from selfnav.sim.env import make_env

    cfg = preset("tiny")
    narrow, wide = make_env(1, cfg, 10), None
    try:
        cfg.env.hfov_deg = 120.0
        wide = make_env(1, cfg, 10)
        a, b = make_eval_set(narrow, 1, n=2, seed=3), make_eval_set(wide, 1, n=2, seed=3)
        assert (a.hfov_deg, b.hfov_deg) == (90.0, 120.0) and a.states == b.states
        assert not np.array_equal(a.views, b.views)
        path = str(tmp_path / "es.npz")
        b.save(path)
        assert EvalSet.load(path).hfov_deg == 120.0
        assert get_eval_set(path, wide, 1, 2).hfov_deg == 120.0
        with pytest.raises(ValueError, match="at 120 degrees, the run renders 32x32 at 90"):
            get_eval_set(path, narrow, 1, 2)
        z = dict(np.load(path))  # as written before the field: no hfov_deg in its meta
        z["meta"] = np.array(json.dumps({"format": "selfnav.evalset/1", "house": "1"}))
        np.savez_compressed(str(tmp_path / "old.npz"), **z)
        assert EvalSet.load(str(tmp_path / "old.npz")).hfov_deg == 90.0
    finally:
        narrow.close()
        if wide is not None:
            wide.close()
