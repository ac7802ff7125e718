"""The actor core: several envs in lockstep, one batched agent step with the latest weights, the stage rollouts, and
the messages they produce. No transport here: `collect()` returns protocol messages, `apply()` takes them.

Rewards are computed for every source at once (`protocol.schema.REWARD_SOURCES`); the learner chooses which to
sum, so one rollout serves ours and every baseline. The reward of step t is earned on arriving at x_{t+1}.

Per env, state is kept by purpose: the env and where its episode stands (`_EnvSlot`), the agent's memory and
features (`agent.step.AgentStep`), its self-set goal (`_Goal`), ground truth for oracle rewards, metrics and
dashboards (`_Truth`, never seen by the agent), and the outgoing chunk (`_Outbox`, named as on the wire).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np
import torch

from selfnav.agent.config import Config
from selfnav.agent.memory import MemoryStep
from selfnav.agent.models import build_models, load_arrays
from selfnav.agent.nets import needs_view_features
from selfnav.agent.rewards import (DenseNavTracker, OracleProgress, curiosity_reward, ec_reward,
                                   oracle_coverage_reward, oracle_goal_reward, reach_streak,
                                   sparse_nav_reward)
from selfnav.agent.step import AgentStep
from selfnav.protocol.codec import Message
from selfnav.protocol.schema import NO_PATH, REWARD_INDEX, REWARD_SOURCES
from selfnav.sim.env import make_env
from selfnav.sim.evalset import make_eval_set
from selfnav.sim.geometry import Coverage, HouseGeometry

ARRIVAL_M = 1.0
"""True distance within which a goal counts as reached (the paper's success radius, as the evaluation's): the
supervised baseline's arrivals and every true-arrival statistic."""


class _Taken(NamedTuple):
    """A step taken and waiting for its reward: x_t, the action, its log-probability and value, and t."""
    obs: np.ndarray
    action: int
    logp: float
    value: float
    t: int
    feat: np.ndarray | None
    """g(x_t), where it goes on the wire."""


@dataclass
class _Goal:
    """The navigation goal the agent set itself (intrinsic: a view and R's key for it, and its memory node)."""
    index: int | None = None
    """Which SMB entry (ours), view of the episode's walk (stages.nav_goals = walked) or eval-set goal (the
    supervised baseline); None while no goal is set."""
    node: int | None = None
    """Its node in the memory graph, for the dense reward (ours: the entry itself; a walked view: the entry R
    localises it at)."""
    key: torch.Tensor | None = None
    """R's memory-side key of the goal view, for the sparse reward R(x_t, x*) > tau."""
    images: list = field(default_factory=list)
    """Every view the policy was shown as its goal this episode, in order (sent with the episode's last chunk): each
    goal's view, and under policy.waypoint_ahead each waypoint's view when it changes."""
    feats: list = field(default_factory=list)
    """g of each of those views, in the same order (for policies that see g)."""
    anchor: int | None = None
    """The SMB entry waypoints lead to (policy.waypoint_ahead): the goal's node (ours), or the entry R localises
    the goal view at (eval-set goals); None without waypoints."""
    shown: int | None = None
    """The SMB entry whose view the policy is shown as the waypoint; None while it is shown the goal's own view."""
    view_id: int = -1
    """Where the current goal's own view is in `images`."""
    dense: DenseNavTracker = field(default_factory=DenseNavTracker)
    last_length: float = math.inf
    """l_{t-1}: the memory-graph distance to the goal a step earlier (ours)."""
    streak: int = 0
    """Steps running on which R(x_t, x*) has exceeded tau_reach for this goal (memory.reach_steps)."""
    distance: float = math.inf
    """The distance from the current view to the goal that the auxiliary loss learns (ppo.distance_coef): l_t for
    ours, the true geodesic distance for eval-set goals."""


@dataclass
class _Truth:
    """Ground truth, for oracle rewards, metrics and dashboards only: never seen by the agent."""
    coverage: Coverage
    progress: OracleProgress
    """New minima of the true distance to the current goal (the oracle_progress reward)."""
    mem_states: list = field(default_factory=list)
    """The body state at which each SMB entry was seen."""
    goal_state: object = None
    goal_arrived: bool = False
    """Whether the agent has come within 1 m (geodesic) of the current goal: a goal counts once in
    `oracle_goals_reached`, however long the agent lingers there."""
    path: list = field(default_factory=list)
    """(x, y) of every step of this episode (dashboards)."""


class _Outbox:
    """The chunk being filled, one list per wire array (`protocol.schema.TRAJ_ARRAYS`)."""

    FIELDS = ("obs", "actions", "logp", "values", "rewards", "dones", "t", "goal_id", "pose", "feat", "goal_dist")

    def __init__(self):
        self.rows = {k: [] for k in self.FIELDS}

    def __len__(self):
        return len(self.rows["obs"])

    def append(self, **row):
        for k in self.FIELDS:
            self.rows[k].append(row[k])

    def arrays(self, obs_shape: tuple[int, int, int]) -> dict[str, np.ndarray]:
        b, T = self.rows, len(self)
        out = {
            "obs": np.stack(b["obs"]) if T else np.zeros((0, *obs_shape), np.uint8),
            "actions": np.asarray(b["actions"], np.int64), "logp": np.asarray(b["logp"], np.float32),
            "values": np.asarray(b["values"], np.float32),
            "rewards": np.stack(b["rewards"]) if T else np.zeros((0, len(REWARD_SOURCES)), np.float32),
            "dones": np.asarray(b["dones"], bool), "t": np.asarray(b["t"], np.int64),
            "goal_id": np.asarray(b["goal_id"], np.int64),
            "pose": np.stack(b["pose"]) if T else np.zeros((0, 4)),
        }
        if T and all(f is not None for f in b["feat"]):
            out["feat"] = np.stack(b["feat"]).astype(np.float32)
        if T and all(d is not None for d in b["goal_dist"]):
            out["goal_dist"] = np.asarray(b["goal_dist"], np.float32)
        return out


@dataclass
class _Walked:
    """Every view of this episode, its g and where it was seen (stages.nav_goals = walked, which draws training
    goals from them): the agent's own record of its walk, and the ground truth of each view for the metrics."""
    obs: list = field(default_factory=list)
    feats: list = field(default_factory=list)
    states: list = field(default_factory=list)


@dataclass
class _EnvSlot:
    """One simulated env and where its episode stands."""
    env: object
    truth: _Truth
    obs: np.ndarray | None = None
    """x_t, the latest view."""
    info: dict | None = None
    pose: np.ndarray | None = None
    t: int = 0
    episode: int = -1
    chunk: int = 0
    taken: _Taken | None = None
    goal: _Goal = field(default_factory=_Goal)
    walked: _Walked = field(default_factory=_Walked)
    out: _Outbox = field(default_factory=_Outbox)
    stats: dict = field(default_factory=dict)


class MapView(NamedTuple):
    """What a map dashboard shows of one env (ground truth, for people): the house, the episode's path, where each
    SMB entry was seen, the memory graph's edges, and the latest view."""
    geometry: HouseGeometry
    path: list
    smb_xy: list
    edges: list
    view: np.ndarray | None
    goal_view: np.ndarray | None = None
    """The current navigation goal's view (None outside navigation or before a goal is set)."""
    goal_xy: tuple | None = None
    """Where the goal view was seen (ground truth)."""


def goal_limit(curriculum: int, update: int, unit: str) -> float | None:
    """How far a training goal may be at navigation update `update` (stages.goal_curriculum): 2 + 8 u / n graph
    edges or 2 + 18 u / n metres, growing over n updates; None (any goal) after them or without a curriculum."""
    if curriculum <= 0 or update >= curriculum:
        return None
    span = 8.0 if unit == "edges" else 18.0
    return 2.0 + span * max(0, update) / curriculum


class ActorCore:
    def __init__(self, cfg: Config, house, run: str, actor_id: str, seed: int = 0, device: str | torch.device = "cpu"):
        self.cfg, self.run, self.id = cfg, run, actor_id
        self.rng = np.random.default_rng(seed)
        torch.manual_seed(seed)
        self.models = {k: m.to(device) for k, m in build_models(cfg).items()}  # batched inference there
        for m in self.models.values():
            m.eval()
        self.versions = {name: -1 for name in self.models}
        self.stage = "rnet"
        self.paused = False
        self.slots = []
        longest = max(cfg.ppo.episode_len, cfg.stages.nav_explore_steps + cfg.stages.nav_steps, cfg.rnet.walk_len)
        for _ in range(cfg.runtime.envs_per_actor):
            env = make_env(house, cfg, max_steps=longest + 1)
            self.slots.append(_EnvSlot(env, self._new_truth(env)))
        self.agent = AgentStep(self.models, cfg, len(self.slots))
        self._next_episode = 0
        self._eval_set = None
        self.steps_done = 0

    # control and weights
    def apply(self, msg: Message) -> None:
        if msg.type == "control":
            if msg.meta["stage"] != self.stage:
                self.stage = msg.meta["stage"]
                for s in self.slots:
                    s.episode = -1  # start afresh in the new stage
            self.paused = msg.meta["command"] != "run"
        elif msg.type == "weights":
            name = msg.meta["model"]
            if name in self.models and msg.meta["version"] != self.versions[name]:
                load_arrays(self.models[name], msg.arrays)
                self.versions[name] = msg.meta["version"]

    def ready(self) -> bool:
        """Whether this stage can run: not paused, and holding the weights it needs."""
        if self.paused or self.stage == "done":
            return False
        need = {"rnet": [], "explore": ["rnet", "explore"], "navigate": ["rnet", "explore", "navigate"]}[self.stage]
        return all(self.versions[n] >= 0 for n in need)

    def map_view(self, i: int = 0) -> MapView:
        """The map dashboard's view of env i."""
        s, memory = self.slots[i], self.agent.memories[i]
        xy = [(st.x, st.y) for st in s.truth.mem_states]
        edges = [[xy[a], xy[b]] for a, b in memory.graph.edges() if a < len(xy) and b < len(xy)]
        goal_view = goal_xy = None
        if self.stage == "navigate" and s.goal.index is not None and s.goal.images:
            goal_view, g = s.goal.images[-1], s.truth.goal_state
            goal_xy = (g.x, g.y) if g is not None else None
        return MapView(s.env.unwrapped.geometry, list(s.truth.path), xy, edges, s.obs, goal_view, goal_xy)

    # rollouts
    def collect(self) -> list[Message]:
        """Run every env for up to one chunk and return the chunks (and finished episodes) as messages."""
        if not self.ready():
            return []
        if self.stage == "rnet":
            return self._walk_chunk()
        return self._policy_chunk()

    def _walk_chunk(self) -> list[Message]:
        out = []
        n, walk_len = self.cfg.runtime.chunk_len, self.cfg.rnet.walk_len
        for s in self.slots:
            if s.episode < 0 or s.t >= walk_len:
                s.obs, info = s.env.reset(seed=int(self.rng.integers(2**31 - 1)))
                s.episode, s.t, s.chunk = self._new_episode(), 0, 0
                s.pose = info["pose"]
            k = min(n, walk_len - s.t)
            obs = np.zeros((k, *s.obs.shape), np.uint8)
            pose = np.zeros((k, 4))
            for i in range(k):
                obs[i], pose[i] = s.obs, s.pose
                if s.t + i + 1 < walk_len:
                    s.obs, _, _, _, info = s.env.step(int(self.rng.integers(0, 3)))
                    s.pose = info["pose"]
            ts = np.arange(s.t, s.t + k)
            s.t += k
            self.steps_done += k
            out.append(Message("walk", {"run": self.run, "actor": self.id, "walk": s.episode, "chunk": s.chunk,
                                        "last": s.t >= walk_len}, {"obs": obs, "t": ts, "pose": pose}))
            s.chunk += 1
        return out

    def _new_episode(self) -> int:
        self._next_episode += 1
        return self._next_episode - 1

    def _episode_len(self) -> int:
        st = self.cfg.stages
        return self.cfg.ppo.episode_len if self.stage == "explore" else st.nav_explore_steps + st.nav_steps

    def _new_truth(self, env) -> _Truth:
        """An episode's ground truth, empty: the one place it is built, so every slot's oracle rewards use the
        config's scales."""
        return _Truth(Coverage(env.unwrapped.geometry), OracleProgress(self.cfg.stages.oracle_progress_per_metre))

    def _reset_slot(self, i: int):
        s = self.slots[i]
        s.obs, info = s.env.reset(seed=int(self.rng.integers(2**31 - 1)))
        s.episode, s.t, s.chunk = self._new_episode(), 0, 0
        self.agent.reset(i)
        s.truth = self._new_truth(s.env)
        s.truth.coverage.visit(s.env.unwrapped.state)
        s.goal = _Goal(dense=DenseNavTracker(self.cfg.memory.dense_rule))
        s.walked = _Walked()
        s.stats = {"reward_" + k: 0.0 for k in REWARD_SOURCES}
        s.stats.update(goals_reached=0, oracle_goals_reached=0, goals_set=0, goal_true_m=0.0, reached_true_m=0.0,
                       reached_within_1m=0)
        s.out = _Outbox()

    def _observe(self, envs: list[int]) -> list[MemoryStep]:
        """The agent step's observation of each env's latest view at its step t; where the view entered the SMB,
        ground truth notes where it was seen."""
        steps = self.agent.observe([self.slots[i].obs for i in envs], [self.slots[i].t for i in envs], envs)
        walked = self.stage == "navigate" and self.cfg.stages.nav_goals == "walked"
        for i, ms in zip(envs, steps):
            s = self.slots[i]
            if ms.inserted:
                s.truth.mem_states.append(s.env.unwrapped.state)
            if walked:
                s.walked.obs.append(s.obs.copy())
                s.walked.feats.append(self.agent.g[i].clone())
                s.walked.states.append(s.env.unwrapped.state)
        return steps

    @torch.no_grad()
    def _policy_chunk(self) -> list[Message]:
        cfg, ep_len = self.cfg, self._episode_len()
        for i, s in enumerate(self.slots):
            if s.episode < 0 or s.t >= ep_len:
                self._reset_slot(i)
        fresh = [i for i in range(len(self.slots)) if self.agent.g[i] is None]
        if fresh:  # x_0 enters the memory at step 0 (no reward: there was no action)
            self._observe(fresh)
        everyone = list(range(len(self.slots)))
        for _ in range(cfg.runtime.chunk_len):
            nav_phase = self.stage == "navigate" and self.slots[0].t >= cfg.stages.nav_explore_steps
            if nav_phase:
                for i, s in enumerate(self.slots):
                    if s.goal.index is None:
                        self._set_goal(i)
                    self._show_waypoint(i)
            goals, goal_feats = self._goals() if nav_phase else (None, None)
            # g(x_t) goes on the wire only for a navigation policy that sees it (policy.see_g) or attends to its
            # recent views (policy.recent_views)
            send_feat = nav_phase and needs_view_features(self.models["navigate"])
            feats = [self.agent.g[i].cpu().numpy().copy() if send_feat else None for i in range(len(self.slots))]
            send_distance = nav_phase and cfg.ppo.distance_coef > 0  # the auxiliary loss's target goes on the wire
            logits, values = self.agent.policy("navigate" if nav_phase else "explore",
                                               [s.obs for s in self.slots], [s.t for s in self.slots], goals,
                                               goal_feats)
            dist = torch.distributions.Categorical(logits=logits)
            actions = dist.sample()
            logps = dist.log_prob(actions)
            for i, s in enumerate(self.slots):
                a = int(actions[i])
                s.taken = _Taken(s.obs, a, float(logps[i]), float(values[i]), s.t, feats[i])
                s.obs, _, _, _, s.info = s.env.step(a)
                s.t += 1
                state = s.env.unwrapped.state
                s.truth.path.append((state.x, state.y))
            memory_steps = self._observe(everyone)
            for i, s in enumerate(self.slots):
                distance = None  # x_t's, before the step's rewards move it on; -1 on the wire: no path
                if send_distance:
                    distance = s.goal.distance if math.isfinite(s.goal.distance) else NO_PATH
                rewards, reached = self._rewards(i, memory_steps[i], nav_phase)
                if nav_phase or self.stage == "explore":
                    k = s.taken
                    # done: the step ended the task (a goal reached); the time limit is not a termination
                    s.out.append(obs=k.obs, actions=k.action, logp=k.logp, values=k.value, rewards=rewards,
                                 dones=reached, t=k.t,
                                 goal_id=len(s.goal.images) - 1 if nav_phase else -1, pose=np.asarray(s.info["pose"]),
                                 feat=k.feat, goal_dist=distance)
                if reached:
                    s.goal.index, s.goal.streak = None, 0  # the next step sets a new goal
                    if cfg.stages.nav_respawn:  # the next trial starts from the entrance
                        self._respawn(i)
            self.steps_done += len(self.slots)
            if self.slots[0].t >= ep_len:
                break
        end_values = self._end_values() if self.slots[0].t >= ep_len else None
        return [self._chunk_message(i, last=s.t >= ep_len, end_value=None if end_values is None else end_values[i])
                for i, s in enumerate(self.slots) if len(s.out) or s.t >= ep_len]

    def _respawn(self, i: int):
        """Env i's agent back at the entrance; its SMB stays, g is of the new view (the policy's next input)."""
        s = self.slots[i]
        s.obs, s.info = s.env.unwrapped.respawn()
        self.agent.g[i] = self.agent.embed([s.obs])[0]
        state = s.env.unwrapped.state
        s.truth.path.append((state.x, state.y))

    def _goals(self) -> tuple[list[np.ndarray], torch.Tensor]:
        """Every env's current goal view and its g: [E] views, [E, D]."""
        return [s.goal.images[-1] for s in self.slots], torch.stack([s.goal.feats[-1] for s in self.slots])

    def _end_values(self) -> np.ndarray:
        """V(x_T) of every env at the time limit: an episode cut by time is not over, so the learner bootstraps
        its last step from the critic (an episode that ended on a goal does not use it)."""
        nav = self.stage == "navigate"
        goals, goal_feats = self._goals() if nav else (None, None)
        _, values = self.agent.policy("navigate" if nav else "explore", [s.obs for s in self.slots],
                                      [s.t for s in self.slots], goals, goal_feats)
        return values.numpy()

    def _set_goal(self, i: int):
        """Ours: a random SMB entry the agent does not already stand at (R(x_t, m) < tau); with nav_goals = walked, a
        random view of the episode's walk so far, by the same rule, heading for the entry R localises it at. The
        supervised baseline (nav_goals = evalset): a random goal of the house's eval set more than 1 m (true
        distance) from the agent, so that, as for ours, a new goal is never one it already stands at (which would pay
        the arrival for nothing)."""
        s, memory, rnet = self.slots[i], self.agent.memories[i], self.models["rnet"]
        goal = s.goal
        limit = goal_limit(self.cfg.stages.goal_curriculum, self.versions["navigate"],
                           "metres" if self.cfg.stages.nav_goals == "evalset" else "edges")
        if self.cfg.stages.nav_goals == "evalset":
            es = self._house_eval_set(s)
            geo = s.env.unwrapped.geometry
            here = geo.state_node(s.env.unwrapped.state)
            field = geo.distance_field(here) if here is not None else None  # one search, not one per goal
            d = np.array([np.inf if field is None or n is None else field[n] for n in map(geo.state_node, es.states)])
            chosen = self.cfg.stages.train_goals
            allowed = np.isin(np.arange(len(es)), chosen) if chosen else np.ones(len(es), bool)
            away = allowed & (d > ARRIVAL_M)
            near = away & (d <= limit) if limit is not None else away  # the curriculum uses the true distance
            pool = next(m for m in (near, away, allowed) if m.any())  # each rule, while any goal meets it
            k = int(self.rng.choice(np.flatnonzero(pool)))
            view = es.views[k]
            goal.index, goal.node, s.truth.goal_state = k, None, es.states[k]
            feat = self.agent.embed([view])[0]
            goal.key = rnet.memory_key(feat[None])[0]
        elif self.cfg.stages.nav_goals == "walked":
            w = s.walked
            far, nodes = memory.view_goal_candidates(self.agent.g[i], torch.stack(w.feats), self.cfg.memory.tau,
                                                     limit)
            k = int(self.rng.choice(far))
            view, feat = w.obs[k], w.feats[k]
            goal.index, goal.node, s.truth.goal_state = k, int(nodes[k]) if nodes[k] >= 0 else None, w.states[k]
            goal.key = rnet.memory_key(feat[None])[0]
        else:
            j = int(self.rng.choice(memory.goal_candidates(self.agent.g[i], self.cfg.memory.tau, limit)))
            view, feat = memory.obs[j], memory.feats[j]
            goal.index, goal.node, s.truth.goal_state, goal.key = j, j, s.truth.mem_states[j], memory.keys[j]
        goal.images.append(view.copy())
        goal.feats.append(feat.clone())
        goal.view_id, goal.shown, goal.anchor = len(goal.images) - 1, None, None
        if self.cfg.policy.waypoint_ahead:
            goal.anchor = goal.node if goal.node is not None else memory.localise(feat)
        s.truth.goal_arrived = False
        true_d = s.env.unwrapped.geometry.geodesic(s.env.unwrapped.state, s.truth.goal_state)
        s.truth.progress.start(true_d)
        goal.dense.reset()
        goal.distance = true_d
        if goal.node is not None:
            goal.last_length = goal.distance = memory.graph.shortest_path_length(memory.prev_closest, goal.node)
            goal.dense(goal.last_length)
        s.stats["goals_set"] += 1
        s.stats["goal_true_m"] += float(min(true_d, 100.0))  # how far training goals are (ground truth, for people)

    def _show_waypoint(self, i: int):
        """policy.waypoint_ahead = k: env i's policy is shown the view of the entry k memory-graph edges along the
        shortest path from its localisation to the goal's entry, or the goal's own view when that entry is nearer or
        out of the graph's reach. A change of view appends it to the views the policy was shown (goal_id follows)."""
        k, goal, memory = self.cfg.policy.waypoint_ahead, self.slots[i].goal, self.agent.memories[i]
        if not k or goal.anchor is None:
            return
        shown = memory.stand_in(goal.anchor, k)
        if shown == goal.shown:
            return
        goal.shown = shown
        if shown is None:  # back to the goal's own view (the first view shown for this goal)
            view, feat = goal.images[goal.view_id], goal.feats[goal.view_id]
        else:
            view, feat = memory.obs[shown], memory.feats[shown]
        goal.images.append(view.copy())
        goal.feats.append(feat.clone())

    def _house_eval_set(self, s: _EnvSlot):
        if self._eval_set is None:
            self._eval_set = make_eval_set(s.env, "actor", self.cfg.stages.eval_goals)
        return self._eval_set

    @torch.no_grad()
    def _rewards(self, i: int, ms: MemoryStep, nav_phase: bool) -> tuple[np.ndarray, bool]:
        """Every reward source for arriving at x_{t+1} (whose SMB update is `ms`), and whether the goal counts as
        reached."""
        s, m, src = self.slots[i], self.cfg.memory, REWARD_INDEX
        r = np.zeros(len(REWARD_SOURCES), np.float32)
        r[src["curiosity"]] = curiosity_reward(ms.novelty, m.tau, m.alpha, ms.full)
        r[src["ec"]] = ec_reward(ms.novelty, m.alpha, m.beta_ec)
        r[src["oracle_coverage"]] = oracle_coverage_reward(s.truth.coverage.visit(s.env.unwrapped.state))
        reached = False
        if nav_phase and s.goal.index is not None:
            rnet, g = self.models["rnet"], self.agent.g[i]
            p_goal = float(torch.sigmoid(rnet.logits_from_keys(rnet.query_key(g[None]), s.goal.key[None]))[0])
            tau_reach = m.tau if m.tau_reach is None else m.tau_reach
            graph_rule = m.reach_graph_edges if s.goal.node is not None else None
            s.goal.streak = reach_streak(s.goal.streak, p_goal, tau_reach)
            r[src["sparse_nav"]] = sparse_nav_reward(p_goal, tau_reach, m.beta_nav, s.goal.last_length, graph_rule,
                                                     s.goal.streak, m.reach_steps)
            true_d = s.env.unwrapped.geometry.geodesic(s.env.unwrapped.state, s.truth.goal_state)
            s.goal.distance = true_d
            if s.goal.node is not None:
                length = self.agent.memories[i].graph.shortest_path_length(ms.closest, s.goal.node)
                r[src["dense_nav"]] = m.beta_dense * s.goal.dense(length)
                s.goal.last_length = s.goal.distance = length
            r[src["oracle_goal"]] = oracle_goal_reward(true_d)
            r[src["oracle_progress"]] = s.truth.progress(true_d)
            if true_d < ARRIVAL_M and not s.truth.goal_arrived:
                s.truth.goal_arrived = True
                s.stats["oracle_goals_reached"] += 1
            # ours decides it has arrived by R; the supervised baseline by the true distance it is trained on
            reached = (true_d < ARRIVAL_M) if self.cfg.stages.nav_goals == "evalset" else r[src["sparse_nav"]] > 0
            s.stats["goals_reached"] += int(reached)
            if reached:  # how far from the goal the agent really was when it decided it had arrived
                s.stats["reached_true_m"] += float(min(true_d, 100.0))
                s.stats["reached_within_1m"] += int(true_d < ARRIVAL_M)
        for k, j in src.items():
            s.stats["reward_" + k] += float(r[j])
        return r, reached

    def _chunk_message(self, i: int, last: bool, end_value: float | None = None) -> Message:
        s, e = self.slots[i], self.cfg.env
        arrays = s.out.arrays((e.height, e.width, 3))
        meta = {"run": self.run, "actor": self.id, "episode": s.episode, "chunk": s.chunk, "last": last,
                "stage": self.stage, "policy_version": self.versions["navigate" if self.stage == "navigate" else
                                                                     "explore"],
                "sources": list(REWARD_SOURCES), "episode_stats": {}}
        if last:
            memory = self.agent.memories[i]
            arrays["mem"], arrays["mem_step"] = memory.export()
            arrays["last_value"] = np.float32(end_value if end_value is not None else 0.0)
            if s.goal.images:
                arrays["goal_images"] = np.stack(s.goal.images)
                arrays["goal_feats"] = torch.stack(s.goal.feats).cpu().numpy()
            meta["episode_stats"] = {**s.stats, "coverage_m2": s.truth.coverage.m2, "memory_size": memory.size,
                                     "graph_edges": len(memory.graph.edges()), "steps": s.t}
        s.chunk += 1
        s.out = _Outbox()
        return Message("traj", meta, arrays)
