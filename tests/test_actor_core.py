"""The actor core on its own: stage gating, chunk contents, reward timing, memory carried once per episode."""

import math

import numpy as np
import pytest
import torch

from selfnav.actors.core import ActorCore
from selfnav.protocol.schema import REWARD_INDEX
from selfnav.agent.config import preset
from selfnav.agent.models import build_models, to_arrays
from selfnav.protocol.codec import Message, decode, encode, weights_checksum


def _weights(models, name, version=0):
    arrays = to_arrays(models[name])
    return Message("weights", {"run": "r", "model": name, "version": version, "checksum": weights_checksum(arrays)},
                   arrays)


def test_explore_chunks_reward_timing_and_memory():
    cfg = preset("tiny")
    cfg.ppo.episode_len, cfg.runtime.chunk_len = 25, 10
    core = ActorCore(cfg, 1, "r", "a0", seed=0)
    core.apply(Message("control", {"run": "r", "stage": "explore", "command": "run", "seq": 1, "versions": {}}))
    assert not core.ready() and core.collect() == []  # no weights yet
    models = build_models(cfg)
    for name in ("rnet", "explore"):
        core.apply(decode(encode(_weights(models, name))))
    assert core.ready()
    chunks = []
    while not chunks or not chunks[-1].meta["last"]:
        chunks += core.collect()
    assert [len(c.arrays["actions"]) for c in chunks] == [10, 10, 5]
    assert [c.meta["chunk"] for c in chunks] == [0, 1, 2]
    assert all("mem" not in c.arrays for c in chunks[:-1])  # the memory travels once, with the last chunk
    last = chunks[-1]
    mem_step = last.arrays["mem_step"]
    assert mem_step[0] == 0  # x_0 enters at step 0
    t = np.concatenate([c.arrays["t"] for c in chunks])
    assert list(t) == list(range(25))
    cur = np.concatenate([c.arrays["rewards"][:, REWARD_INDEX["curiosity"]] for c in chunks])
    # the curiosity reward of step t is paid on arriving at x_{t+1}: exactly when an entry was inserted at t + 1
    inserted_at = set(int(s) for s in mem_step[1:])
    assert [t_ for t_ in range(25) if cur[t_] > 0] == sorted(s - 1 for s in inserted_at)
    # the time limit is not a termination: no step is done, and the last chunk carries V(x_T) to bootstrap from
    assert not np.concatenate([c.arrays["dones"] for c in chunks]).any()
    s = core.slots[0]
    _, v_end = core.agent.policy("explore", [s.obs], [s.t])
    assert float(last.arrays["last_value"]) == pytest.approx(float(v_end[0]), abs=1e-6)
    assert float(last.arrays["last_value"]) != 0.0
    stats = last.meta["episode_stats"]
    assert stats["memory_size"] == len(mem_step) and stats["coverage_m2"] >= 1
    for c in chunks:
        decode(encode(c))  # every chunk is a valid wire message


def _navigate_on_the_goal(tau: float, tau_reach: float | None = None, reach_steps: int = 1):
    """A navigation episode of an agent that turns in place, its every goal set where it stands; R says "reached"
    never (tau near 1) or always (tau near 0). Returns the episode's stats."""
    cfg = preset("tiny")
    cfg.memory.tau, cfg.memory.tau_reach, cfg.memory.reach_steps = tau, tau_reach, reach_steps
    core = ActorCore(cfg, 1, "r", "a0", seed=0)
    core.apply(Message("control", {"run": "r", "stage": "navigate", "command": "run", "seq": 1, "versions": {}}))
    models = build_models(cfg)
    for name in ("explore", "navigate"):
        with torch.no_grad():
            models[name].pi.bias.copy_(torch.tensor([-50.0, 50.0, -50.0]))  # always turn left: never moves
    for name in ("rnet", "explore", "navigate"):
        core.apply(_weights(models, name))

    def goal_here(i):
        s = core.slots[i]
        s.goal.index, s.goal.node, s.goal.key = 0, None, core.agent.memories[i].keys[0]
        s.goal.images.append(s.obs.copy())
        s.goal.feats.append(core.agent.g[i].clone())
        s.truth.goal_state, s.truth.goal_arrived = s.env.unwrapped.state, False
        s.stats["goals_set"] += 1

    core._set_goal = goal_here
    chunks = []
    while not chunks or not chunks[-1].meta["last"]:
        chunks += core.collect()
    return chunks[-1].meta["episode_stats"], cfg


def test_oracle_goals_reached_counts_goals_not_steps():
    """An agent that turns in place on its goal is within 1 m at every navigation step: one goal, one arrival."""
    stats, cfg = _navigate_on_the_goal(tau=0.999999)  # R never says "reached", so the goal is never switched
    assert stats["goals_set"] == 1 and stats["goals_reached"] == 0
    assert stats["oracle_goals_reached"] == 1  # counting steps would give cfg.stages.nav_steps (30)


def test_the_true_distance_of_each_reached_is_recorded():
    stats, cfg = _navigate_on_the_goal(tau=1e-6)  # R says "reached" at every step: a new goal each step
    assert stats["goals_reached"] == cfg.stages.nav_steps == stats["goals_set"]  # the last arrival ends the episode
    assert stats["reached_within_1m"] == stats["goals_reached"] and stats["reached_true_m"] == 0.0
    assert stats["oracle_goals_reached"] == stats["goals_reached"]  # each goal counted once


def test_tau_reach_decides_arrival_apart_from_novelty():
    stats, _ = _navigate_on_the_goal(tau=1e-6, tau_reach=0.999999)  # novelty's tau would fire at every step
    assert stats["goals_reached"] == 0 and stats["reward_sparse_nav"] == 0.0 and stats["goals_set"] == 1


def test_reach_steps_holds_each_goal_for_its_steps_and_starts_the_count_again():
    """R says "reached" at every step; with reach_steps 2 each goal takes two steps, the count starting afresh for
    the next goal (carried over, every goal after the first would be reached on its first step)."""
    stats, cfg = _navigate_on_the_goal(tau=1e-6, reach_steps=2)
    assert stats["goals_reached"] == cfg.stages.nav_steps // 2 == stats["goals_set"]
    assert stats["reward_sparse_nav"] == cfg.memory.beta_nav * stats["goals_reached"]


def _chain_memory_actor(cfg):
    """An actor in the navigation stage whose env 0 holds a scripted SMB: a chain graph 0 -> 1 -> 2 -> 3 -> 4, the
    agent localised at entry 0."""
    core = ActorCore(cfg, 1, "r", "a0", seed=0)
    core.apply(Message("control", {"run": "r", "stage": "navigate", "command": "run", "seq": 1, "versions": {}}))
    models = build_models(cfg)
    for name in ("rnet", "explore", "navigate"):
        core.apply(_weights(models, name))
    core._reset_slot(0)
    core._observe([0])
    memory, s = core.agent.memories[0], core.slots[0]
    memory.size = 5
    memory.graph.out = [{1}, {2}, {3}, {4}, set()]
    memory.graph.version += 1
    memory.prev_closest = 0
    s.truth.mem_states = [s.env.unwrapped.state] * 5
    return core


class _PickLast:
    def choice(self, options):
        return options[-1]


def test_goal_curriculum_picks_near_entries_first():
    for curriculum, expect in ((0, 4), (10, 2)):  # update 0 of 10: within 2 edges of p = 0
        cfg = preset("tiny")
        cfg.memory.tau, cfg.stages.goal_curriculum = 0.999999, curriculum  # every entry counts as far from here
        core = _chain_memory_actor(cfg)
        core.rng = _PickLast()
        core._set_goal(0)
        assert core.slots[0].goal.node == expect


def _dense_on_the_scripted_path(cfg):
    """The dense rewards the actor pays on a chain graph 0 -> 1 -> 2 -> 3 -> 4 with goal 4, primed at the goal's
    setting from p = 0 (l = 4), along the localisation path 1, 3 (a jump), 2, 0, 4 (l = 3, 1, 2, 4, 0); and the
    goal's tracker."""
    from selfnav.agent.memory import MemoryStep

    core = _chain_memory_actor(cfg)
    s = core.slots[0]

    class Pick4:  # the goal: entry 4
        def choice(self, options):
            return 4

    core.rng = Pick4()
    core._set_goal(0)
    assert s.goal.node == 4
    dense = [float(core._rewards(0, MemoryStep(0.0, False, False, c), True)[0][REWARD_INDEX["dense_nav"]])
             for c in (1, 3, 2, 0, 4)]
    return dense, s.goal.dense


def test_dense_reward_through_the_actor_on_a_scripted_path():
    """Eq. 7 in the actor: the scripted path (l = 4, then 3, 1, 2, 4, 0) pays max(0, min earlier l - l) = 1, 2, 0,
    0, 1, times memory.beta_dense."""
    cfg = preset("tiny")
    cfg.memory.beta_dense = 0.5
    dense, _ = _dense_on_the_scripted_path(cfg)
    assert dense == [0.5, 1.0, 0.0, 0.0, 0.5]


def test_dense_progress_rule_through_the_actor():
    """memory.dense_rule=progress reaches the actor's reward: the scripted path (l = 4, then 3, 1, 2, 4, 0) pays
    the signed l_{t-1} - l_t = 1, 2, -1, -2, 4, whose sum is the starting distance 4."""
    cfg = preset("tiny")
    cfg.memory.dense_rule = "progress"
    dense, tracker = _dense_on_the_scripted_path(cfg)
    assert dense == [1.0, 2.0, -1.0, -2.0, 4.0]
    assert tracker.rule == "progress"


def test_oracle_progress_through_the_actor():
    """The supervised baseline's dense oracle reward: each step pays per_metre times the true distance gained over
    the closest so far to its eval-set goal, so a goal's rewards sum to its start distance minus the closest. The
    body is placed on the other eval-set states in turn (nearer and farther ones)."""
    from selfnav.agent.memory import MemoryStep

    cfg = preset("tiny")
    cfg.stages.nav_goals, cfg.stages.oracle_progress_per_metre, cfg.stages.eval_goals = "evalset", 3.0, 12
    core = _chain_memory_actor(cfg)
    core._set_goal(0)
    s = core.slots[0]
    base, geo, goal = s.env.unwrapped, s.env.unwrapped.geometry, s.truth.goal_state
    d0 = closest = geo.geodesic(base.state, goal)
    paid = []
    for k, state in enumerate(core._eval_set.states):
        if k == s.goal.index:
            continue
        base.state = state
        d = geo.geodesic(state, goal)
        r = float(core._rewards(0, MemoryStep(0.0, False, False, 0), True)[0][REWARD_INDEX["oracle_progress"]])
        assert r == pytest.approx(3.0 * max(0.0, closest - d))
        paid.append(r)
        closest = min(closest, d)
    assert sum(paid) > 0 and 0 in paid  # some steps came closer, some did not
    assert sum(paid) == pytest.approx(3.0 * (d0 - closest))


def test_goal_curriculum_limits():
    from selfnav.actors.core import goal_limit

    assert goal_limit(0, 5, "edges") is None  # no curriculum: any goal, as the paper
    assert goal_limit(40, 0, "edges") == 2.0 and goal_limit(40, 20, "edges") == 6.0
    assert goal_limit(40, 40, "edges") is None
    assert goal_limit(40, 20, "metres") == 11.0


def test_memory_graph_distances_from():
    from selfnav.agent.memory import MemoryGraph

    g = MemoryGraph()
    for _ in range(4):
        g.add_node()
    g.add_edge(0, 1)
    g.add_edge(1, 2)
    g.add_edge(2, 0)
    assert list(g.distances_from(0)) == [0, 1, 2, float("inf")]
    assert list(g.distances_from(2)) == [1, 2, 0, float("inf")]


def test_supervised_goal_curriculum_picks_near_eval_goals():
    cfg = preset("tiny")
    cfg.stages.nav_goals, cfg.stages.goal_curriculum, cfg.stages.eval_goals = "evalset", 10, 20
    core = _chain_memory_actor(cfg)
    core.rng = _PickLast()
    core._set_goal(0)
    s = core.slots[0]
    geo = s.env.unwrapped.geometry
    assert geo.geodesic(s.env.unwrapped.state, s.truth.goal_state) <= 2.0 + 1e-6  # update 0: within 2 m
    es = core._eval_set
    far = max(es.states, key=lambda st: geo.geodesic(s.env.unwrapped.state, st))
    assert geo.geodesic(s.env.unwrapped.state, far) > 2.0  # so the limit did choose


class _PickFirst:
    def choice(self, options):
        return options[0]

    def integers(self, n):
        return 0


def test_a_supervised_goal_is_never_one_the_agent_stands_at():
    """nav_goals=evalset: standing on eval goal 0 (or within 1 m of it), the next goal is another one more than 1 m
    away, as ours never gets an SMB entry it already stands at; a first-choice draw would otherwise give goal 0."""
    cfg = preset("tiny")
    cfg.stages.nav_goals, cfg.stages.eval_goals = "evalset", 12
    core = _chain_memory_actor(cfg)
    s = core.slots[0]
    es = core._house_eval_set(s)
    base, geo = s.env.unwrapped, s.env.unwrapped.geometry
    base.state = es.states[0]
    core.rng = _PickFirst()
    core._set_goal(0)
    assert s.goal.index != 0 and geo.geodesic(base.state, s.truth.goal_state) > 1.0


def test_train_goals_restrict_the_supervised_draw():
    """stages.train_goals: the supervised baseline's goals come from those eval-set indices only."""
    cfg = preset("tiny")
    cfg.stages.nav_goals, cfg.stages.eval_goals = "evalset", 12
    core = _chain_memory_actor(cfg)
    core.rng = _PickFirst()
    core._set_goal(0)
    unrestricted = core.slots[0].goal.index
    cfg.stages.train_goals = (11,)
    assert unrestricted != 11  # so the restriction is what picks it
    for _ in range(3):
        core._set_goal(0)
        assert core.slots[0].goal.index == 11


def test_respawn_after_an_arrival_starts_the_next_trial_at_the_entrance():
    """stages.nav_respawn: the step that reaches a goal is done, the next step acts from the entrance's view, and
    the SMB is kept."""
    cfg = preset("tiny")
    cfg.stages.nav_respawn = True
    core = ActorCore(cfg, 1, "r", "a0", seed=0)
    core.apply(Message("control", {"run": "r", "stage": "navigate", "command": "run", "seq": 1, "versions": {}}))
    models = build_models(cfg)
    for name in ("rnet", "explore", "navigate"):
        core.apply(_weights(models, name))
    s, base = core.slots[0], core.slots[0].env.unwrapped
    original = core._rewards
    seen = {}

    def reach_once(i, ms, nav_phase):
        r, _ = original(i, ms, nav_phase)
        if nav_phase and "t" not in seen:
            seen.update(t=s.t - 1, state=base.state, memory=core.agent.memories[i].size)
            return r, True
        return r, False

    core._rewards = reach_once
    rows = {k: [] for k in ("obs", "dones", "t")}
    chunks = []
    while not chunks or not chunks[-1].meta["last"]:
        chunks = core.collect()
        for c in chunks:
            for k in rows:
                rows[k].append(c.arrays[k])
    obs, dones, t = (np.concatenate(rows[k]) for k in ("obs", "dones", "t"))
    k = int(np.flatnonzero(t == seen["t"])[0])
    assert seen["state"] != base._start[0]  # it was away from the entrance when it arrived
    assert dones[k] and dones.sum() == 1
    entrance = base.render_view(*base._start)
    assert np.array_equal(obs[k + 1], entrance)  # the next trial acts from the entrance
    assert core.agent.memories[0].size >= seen["memory"]  # the SMB was kept


def _navigating_actor(cfg):
    """An actor in the navigation stage holding one untrained set of weights (torch seed 0): (actor, models)."""
    core = ActorCore(cfg, 1, "r", "a0", seed=0)
    core.apply(Message("control", {"run": "r", "stage": "navigate", "command": "run", "seq": 1, "versions": {}}))
    torch.manual_seed(0)
    models = build_models(cfg)
    for name in ("rnet", "explore", "navigate"):
        core.apply(_weights(models, name))
    return core, models


def _episode_through_the_learner(cfg, core, models, tmp_path):
    """One whole episode of the actor, through the codec to a learner holding the same weights: (the chunks, the
    learner, its batch of that episode)."""
    from selfnav.learner.core import LearnerCore
    chunks = []
    while not chunks or not chunks[-1].meta["last"]:
        chunks += core.collect()
    learner = LearnerCore(cfg, "r", str(tmp_path), log=lambda s: None)
    learner.stage, learner.versions["navigate"] = "navigate", 0
    for name in ("rnet", "navigate"):
        learner.models[name].load_state_dict(models[name].state_dict())
    for c in chunks:
        learner.handle(decode(encode(c)), "selfnav/r/traj/a0")
    (ep,) = learner.episodes
    return chunks, learner, learner.make_batch([ep], version=0)[0]


def test_recent_views_the_actor_acted_on_are_those_the_learner_scores(tmp_path):
    """policy.recent_views: the actor's log-probabilities (its last views, step by step) equal the learner's
    recomputation on the assembled episode (the episode's own views, batched), so PPO's ratio starts at 1; without
    the recent views the learner would score other probabilities."""
    from selfnav.learner.ppo import policy_forward
    cfg = preset("tiny")
    cfg.policy.recent_views = 4
    core, models = _navigating_actor(cfg)
    chunks, learner, batch = _episode_through_the_learner(cfg, core, models, tmp_path)
    assert all("feat" in c.arrays for c in chunks if len(c.arrays["actions"]))
    assert (batch["recent_step"][0] == batch["t"][0]).all()
    pol = learner.models["navigate"].eval()
    with torch.no_grad():
        logp = torch.distributions.Categorical(logits=policy_forward(pol, batch)[0]).log_prob(batch["actions"])
        blind = {k: v for k, v in batch.items() if k != "recent_step"}
        blind["recent_step"] = torch.full_like(batch["t"], -1)  # the same steps, no recent view seen
        logp_blind = torch.distributions.Categorical(logits=policy_forward(pol, blind)[0]).log_prob(batch["actions"])
    assert torch.allclose(logp[0], batch["logp"][0], atol=1e-5)
    assert not torch.allclose(logp_blind[0], batch["logp"][0], atol=1e-4)


def test_waypoints_show_the_next_entry_of_the_path_then_the_goal():
    """policy.waypoint_ahead=1 on the chain 0 -> 1 -> 2 -> 3 -> 4, goal entry 4, localised at 0: the policy is
    shown entry 1's view (appended to the views shown, so goal_id follows); localised at 3 it is one edge from the
    goal and is shown the goal's own view again; at 2, entry 3. Without waypoints the goal's view stays."""
    for ahead in (0, 1):
        cfg = preset("tiny")
        cfg.policy.waypoint_ahead = ahead
        core = _chain_memory_actor(cfg)
        memory, goal = core.agent.memories[0], core.slots[0].goal
        for j in range(5):
            memory.obs[j] = j  # each entry's view told apart by its value
        core.rng = type("Pick4", (), {"choice": lambda self, options: 4})()
        core._set_goal(0)
        shown = []
        for here in (0, 0, 3, 2):
            memory.prev_closest = here
            core._show_waypoint(0)
            shown.append(int(core._goals()[0][0].flat[0]))
        assert shown == ([4, 4, 4, 4] if ahead == 0 else [1, 1, 4, 3])
        assert len(goal.images) == len(goal.feats) == (1 if ahead == 0 else 4)
        assert goal.anchor == (4 if ahead else None)


def test_waypoint_views_the_actor_acted_on_are_those_the_learner_scores(tmp_path):
    """policy.waypoint_ahead: over a whole navigation episode, the actor's log-probabilities (each step's shown
    view) equal the learner's recomputation from the wire's goal_images and goal_id, so PPO's ratio starts at 1.
    An untrained R makes no loops in the graph, so the waypoints are scripted: a new entry every 5 steps."""
    from selfnav.learner.ppo import policy_forward
    cfg = preset("tiny")
    cfg.policy.waypoint_ahead = 1
    cfg.memory.tau = 0.9  # a fuller SMB, so that waypoints differ from goals
    core, models = _navigating_actor(cfg)
    memory, calls = core.agent.memories[0], []
    memory.waypoint = lambda goal, ahead: calls.append(goal) or (len(calls) // 5) % memory.size
    chunks, learner, batch = _episode_through_the_learner(cfg, core, models, tmp_path)
    assert calls
    shown = len(learner.episodes[0]["goal_images"])
    assert shown > chunks[-1].meta["episode_stats"]["goals_set"]  # some waypoint views were shown
    pol = learner.models["navigate"].eval()
    with torch.no_grad():
        logp = torch.distributions.Categorical(logits=policy_forward(pol, batch)[0]).log_prob(batch["actions"])
    assert torch.allclose(logp[0], batch["logp"][0], atol=1e-5)


@pytest.mark.parametrize("goals", ["memory", "walked", "evalset"])
def test_goal_distances_on_the_wire_are_those_of_the_views_acted_on(goals, tmp_path, monkeypatch):
    """ppo.distance_coef: each navigation step's goal_dist, through the codec to the learner's batch, is the distance
    from the view the policy acted on (x_t, before its action) to the goal it was heading for: ours, the memory-graph
    distance from x_t's localisation to the goal's entry (-1 where there is no path); eval-set goals, the true
    geodesic distance. Measured here beside the env, just before each of its steps; without the coefficient no
    goal_dist is sent. An untrained R's graph has no loops, so its distances are scripted: they change every step
    (a goal_dist taken after the step's reward would be the next step's), with no path every seventh."""
    from selfnav.agent.memory import MemoryGraph

    cfg = preset("tiny")
    cfg.ppo.distance_coef = 1.0
    cfg.stages.nav_goals = goals
    core, models = _navigating_actor(cfg)
    monkeypatch.setattr(MemoryGraph, "shortest_path_length",
                        lambda self, a, b: math.inf if core.slots[0].t % 7 == 6 else float(core.slots[0].t % 5))
    s, memory = core.slots[0], core.agent.memories[0]
    env_step, seen = s.env.step, []

    def step(action):  # the distance of the view about to be left, as each method's reward measures it
        if core.slots[0].t >= cfg.stages.nav_explore_steps:
            if goals != "evalset":
                seen.append(memory.graph.shortest_path_length(memory.prev_closest, s.goal.node))
            else:
                seen.append(s.env.unwrapped.geometry.geodesic(s.env.unwrapped.state, s.truth.goal_state))
        return env_step(action)

    s.env.step = step
    chunks, learner, batch = _episode_through_the_learner(cfg, core, models, tmp_path)
    n = int(batch["valid"][0].sum())
    assert n == len(seen) == cfg.stages.nav_steps
    expect = torch.tensor([d if np.isfinite(d) else -1.0 for d in seen], dtype=torch.float32)  # -1: no path
    assert torch.equal(batch["goal_dist"][0, :n], expect)
    assert np.isfinite(seen).any() and len(set(seen)) > 3  # distances that tell steps apart
    cfg.ppo.distance_coef = 0.0
    core, models = _navigating_actor(cfg)
    chunks = []
    while not chunks or not chunks[-1].meta["last"]:
        chunks += core.collect()
    assert not any("goal_dist" in c.arrays for c in chunks)


def test_walked_goals_are_views_of_the_episode_heading_for_their_localised_entries():
    """stages.nav_goals = walked: the actor's record of its walk holds every view of the episode, x_0 on, each with
    the state it was seen at (checked against the env, step by step); every goal set is one of those views, drawn
    from views it does not stand at (R(x_t, v) < tau) and not from the SMB entries alone, its ground truth that
    view's state, its R key that of the view, and its memory node the entry R localises it at (the node the dense
    reward measures the graph distance to)."""
    cfg = preset("tiny")
    cfg.stages.nav_goals, cfg.memory.tau = "walked", 0.5208  # untrained R (torch seed 0) says 0.519-0.524
    core, _ = _navigating_actor(cfg)
    s, memory, rnet = core.slots[0], core.agent.memories[0], core.models["rnet"]
    seen, set_goal, goals, ruled, away = [], core._set_goal, [], [], []
    env_step, env_reset = s.env.step, s.env.reset

    def reset(**kw):
        out = env_reset(**kw)
        seen.append((out[0].copy(), s.env.unwrapped.state))
        return out

    def step(action):
        out = env_step(action)
        seen.append((out[0].copy(), s.env.unwrapped.state))
        return out

    def checked_set_goal(i):
        walked = len(s.walked.obs)
        assert walked == s.t + 1 == len(seen)  # x_0 .. x_t, nothing else
        for (obs, state), o, st in zip(seen, s.walked.obs, s.walked.states):
            assert np.array_equal(obs, o) and state == st
        with torch.no_grad():
            p = torch.sigmoid(rnet.logits_from_keys(rnet.query_key(core.agent.g[i][None]),
                                                    rnet.memory_key(torch.stack(s.walked.feats))))
        set_goal(i)
        k, goal = s.goal.index, s.goal
        assert 0 <= k < walked
        assert np.array_equal(goal.images[-1], s.walked.obs[k]) and s.truth.goal_state == s.walked.states[k]
        far = p < cfg.memory.tau
        if far.any():
            assert far[k]
        ruled.append(0 < int(far.sum()) < len(far))
        assert torch.allclose(goal.key, rnet.memory_key(s.walked.feats[k][None])[0])
        assert goal.node == memory.localise(s.walked.feats[k])
        goals.append(k)
        geo = s.env.unwrapped.geometry
        away.append(min(geo.geodesic(s.env.unwrapped.state, s.walked.states[k]), 100.0))

    s.env.reset, s.env.step, core._set_goal = reset, step, checked_set_goal
    chunks = []
    while not chunks or not chunks[-1].meta["last"]:
        chunks += core.collect()
    assert len(goals) == chunks[-1].meta["episode_stats"]["goals_set"] >= 1
    entry_steps = set(memory.steps[: memory.size].tolist())
    assert any(ruled)  # the rule chose among views, some far and some not (tau sits inside untrained R's range)
    assert any(k not in entry_steps for k in goals)  # views, not only SMB entries (index k is step k's view)
    stats = chunks[-1].meta["episode_stats"]  # how far each goal was when set, summed (ground truth, for people)
    assert stats["goal_true_m"] == pytest.approx(sum(away)) and sum(away) > 0


def test_the_learners_episode_figures_by_hand():
    """Per-episode means; the true distance per goal set and per "reached" (not per episode); the reward sums."""
    from selfnav.learner.core import episode_figures

    a = {"coverage_m2": 10.0, "goals_set": 3, "goal_true_m": 6.0, "goals_reached": 2, "reached_true_m": 3.0,
         "reached_within_1m": 1, "reward_curiosity": 1.0}
    b = {"coverage_m2": 20.0, "goals_set": 1, "goal_true_m": 4.0, "goals_reached": 0, "reached_true_m": 0.0,
         "reached_within_1m": 0}
    row = episode_figures([a, b])
    assert row["episode/coverage_m2"] == 15.0 and row["episode/goals_set"] == 2.0
    assert row["episode/goal_true_m"] == 2.5  # 10 m over 4 goals, not the mean of 2 and 4
    assert row["episode/reached_true_m"] == 1.5 and row["episode/reached_within_1m"] == 0.5  # over 2 arrivals
    assert row["reward/curiosity"] == 0.5 and "episode/memory_size" not in row
    old = {"goals_set": 5}  # an actor that does not send goal_true_m: its goals are left out of the mean
    assert episode_figures([a, old])["episode/goal_true_m"] == 2.0
    assert "episode/goal_true_m" not in episode_figures([old]) and "episode/reached_true_m" not in \
        episode_figures([b])
