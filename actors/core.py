"""The actor core: several envs in lockstep, batched inference with the latest weights, the stage rollouts, and
the messages they produce. No transport here: `collect()` returns protocol messages, `apply()` takes them.

Rewards are computed for every source at once (`protocol.schema.REWARD_SOURCES`); the learner chooses which to
sum, so one rollout serves ours and every baseline. The reward of step t is earned on arriving at x_{t+1}.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import torch

from actors.geometry import Coverage
from agent.config import Config
from agent.memory import SceneMemory, memory_batch
from agent.models import build_models, load_arrays
from agent.rewards import (DenseNavTracker, curiosity_reward, ec_reward, oracle_coverage_reward, oracle_goal_reward,
                           sparse_nav_reward)
from protocol.codec import Message
from protocol.schema import REWARD_SOURCES

SRC = {name: i for i, name in enumerate(REWARD_SOURCES)}


@dataclass
class _EnvSlot:
    env: object
    memory: SceneMemory
    coverage: Coverage
    obs: np.ndarray | None = None
    g: torch.Tensor | None = None
    t: int = 0
    episode: int = -1
    chunk: int = 0
    buf: dict = field(default_factory=dict)
    goal: int | None = None
    goal_node: int | None = None
    goal_state: object = None
    goal_key: torch.Tensor | None = None
    goal_images: list = field(default_factory=list)
    dense: DenseNavTracker = field(default_factory=DenseNavTracker)
    stats: dict = field(default_factory=dict)
    mem_states: list = field(default_factory=list)
    """Ground-truth body state of each SMB entry: for oracle rewards and metrics only, never for the agent."""
    prev: tuple | None = None
    path: list = field(default_factory=list)
    """Ground-truth (x, y) of this episode, for dashboards only."""
    info: dict | None = None
    pose: np.ndarray | None = None


class ActorCore:
    def __init__(self, cfg: Config, house, run: str, actor_id: str, seed: int = 0):
        from learner.rnet_job import make_env

        self.cfg, self.run, self.id = cfg, run, actor_id
        self.rng = np.random.default_rng(seed)
        torch.manual_seed(seed)
        self.models = build_models(cfg)
        for m in self.models.values():
            m.eval()
        self.versions = {name: -1 for name in self.models}
        self.stage = "rnet"
        self.paused = False
        e = cfg.env
        self.slots = []
        longest = max(cfg.ppo.episode_len, cfg.stages.nav_explore_steps + cfg.stages.nav_steps, cfg.rnet.walk_len)
        for _ in range(cfg.runtime.envs_per_actor):
            env = make_env(house, cfg, max_steps=longest + 1)
            mem = SceneMemory(self.models["rnet"], cfg.memory.tau, cfg.memory.capacity, (e.height, e.width, 3))
            self.slots.append(_EnvSlot(env, mem, Coverage(env.unwrapped.geometry)))
        self._next_episode = 0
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
        n = self.cfg.runtime.chunk_len
        for s in self.slots:
            if s.episode < 0 or s.t >= self.cfg.rnet.walk_len:
                s.obs, info = s.env.reset(seed=int(self.rng.integers(2**31 - 1)))
                s.episode, s.t, s.chunk = self._new_episode(), 0, 0
                s.pose = info["pose"]
            k = min(n, self.cfg.rnet.walk_len - s.t)
            obs = np.zeros((k, *s.obs.shape), np.uint8)
            pose = np.zeros((k, 4))
            for i in range(k):
                obs[i], pose[i] = s.obs, s.pose
                if s.t + i + 1 < self.cfg.rnet.walk_len:
                    s.obs, _, _, _, info = s.env.step(int(self.rng.integers(0, 3)))
                    s.pose = info["pose"]
            ts = np.arange(s.t, s.t + k)
            s.t += k
            self.steps_done += k
            out.append(Message("walk", {"run": self.run, "actor": self.id, "walk": s.episode, "chunk": s.chunk,
                                        "last": s.t >= self.cfg.rnet.walk_len}, {"obs": obs, "t": ts, "pose": pose}))
            s.chunk += 1
        return out

    def _new_episode(self) -> int:
        self._next_episode += 1
        return self._next_episode - 1

    def _episode_len(self) -> int:
        st = self.cfg.stages
        return self.cfg.ppo.episode_len if self.stage == "explore" else st.nav_explore_steps + st.nav_steps

    @torch.no_grad()
    def _embed_all(self, obs_list) -> torch.Tensor:
        return self.models["rnet"].embed(torch.from_numpy(np.stack(obs_list)))

    def _reset_slot(self, s: _EnvSlot):
        s.obs, info = s.env.reset(seed=int(self.rng.integers(2**31 - 1)))
        s.episode, s.t, s.chunk = self._new_episode(), 0, 0
        s.memory.reset()
        s.coverage = Coverage(s.env.unwrapped.geometry)
        s.coverage.visit(s.env.unwrapped.state)
        s.goal, s.goal_images, s.mem_states, s.path = None, [], [], []
        s.dense.reset()
        s.stats = {"reward_" + k: 0.0 for k in REWARD_SOURCES}
        s.stats.update(goals_reached=0, oracle_goals_reached=0, goals_set=0)
        s.g = None
        s.buf = _empty_buf()

    @torch.no_grad()
    def _policy_chunk(self) -> list[Message]:
        cfg, L = self.cfg, self._episode_len()
        for s in self.slots:
            if s.episode < 0 or s.t >= L:
                self._reset_slot(s)
        fresh = [s for s in self.slots if s.g is None]
        if fresh:  # x_0 enters the memory at step 0 (no reward: there was no action)
            g0 = self._embed_all([s.obs for s in fresh])
            for s, g in zip(fresh, g0):
                s.g = g
                if s.memory.step(g, s.obs, 0).inserted:
                    s.mem_states.append(s.env.unwrapped.state)
        out: list[Message] = []
        for _ in range(cfg.runtime.chunk_len):
            nav_phase = self.stage == "navigate" and self.slots[0].t >= cfg.stages.nav_explore_steps
            if nav_phase:
                for s in self.slots:
                    if s.goal is None:
                        self._set_goal(s)
            policy = self.models["navigate" if nav_phase else "explore"]
            logits, values = self._act(policy, nav_phase)
            dist = torch.distributions.Categorical(logits=logits)
            actions = dist.sample()
            logps = dist.log_prob(actions)
            new_obs = []
            for i, s in enumerate(self.slots):
                a = int(actions[i])
                s.prev = (s.obs, a, float(logps[i]), float(values[i]), s.t)
                s.obs, _, _, _, s.info = s.env.step(a)
                new_obs.append(s.obs)
            g_new = self._embed_all(new_obs)
            for i, s in enumerate(self.slots):
                s.t += 1
                s.path.append((s.env.unwrapped.state.x, s.env.unwrapped.state.y))
                rewards, reached = self._rewards(s, g_new[i], nav_phase)
                s.g = g_new[i]
                if nav_phase or self.stage == "explore":
                    o, a, lp, v, t = s.prev
                    done = s.t >= L or reached
                    _append(s.buf, obs=o, action=a, logp=lp, value=v, rewards=rewards, done=done, t=t,
                            goal_id=len(s.goal_images) - 1 if nav_phase else -1, pose=np.asarray(s.info["pose"]))
                if reached:
                    s.goal = None  # the next step sets a new goal
            self.steps_done += len(self.slots)
            if self.slots[0].t >= L:
                break
        for s in self.slots:
            if s.buf["obs"] or s.t >= L:
                out.append(self._chunk_message(s, last=s.t >= L))
        return out

    def _act(self, policy, nav_phase):
        """Batched policy step over all envs, each seeing its own M_{t-1} (padded)."""
        obs = torch.from_numpy(np.stack([s.obs for s in self.slots]))[:, None]  # [E, 1, H, W, 3]
        t = torch.tensor([[s.t] for s in self.slots])
        mem, mem_step = memory_batch([s.memory for s in self.slots])
        goal = None
        if nav_phase:
            goal = torch.from_numpy(np.stack([s.goal_images[-1] for s in self.slots]))[:, None]
        logits, values = policy(obs, t, mem, mem_step, goal)
        return logits[:, 0], values[:, 0]

    def _set_goal(self, s: _EnvSlot):
        """Ours: a random SMB entry the agent does not already stand at (R(x_t, m) < tau). The supervised baseline
        (nav_goals = evalset): a random goal of the house's eval set."""
        rnet = self.models["rnet"]
        if self.cfg.stages.nav_goals == "evalset":
            es = self._eval_set(s)
            k = int(self.rng.integers(len(es)))
            view = es.views[k]
            s.goal, s.goal_node, s.goal_state = k, None, es.states[k]
            s.goal_key = rnet.memory_key(rnet.embed(torch.from_numpy(view)[None]))[0]
        else:
            probs = s.memory.reach_probs(s.g).numpy()
            far = np.flatnonzero(probs < self.cfg.memory.tau)
            j = int(self.rng.choice(far if len(far) else np.arange(s.memory.size)))
            view = s.memory.obs[j]
            s.goal, s.goal_node, s.goal_state, s.goal_key = j, j, s.mem_states[j], s.memory.keys[j]
        s.goal_images.append(view.copy())
        s.dense.reset()
        if s.goal_node is not None:
            s.dense(s.memory.graph.shortest_path_length(s.memory.prev_closest, s.goal_node))
        s.stats["goals_set"] += 1

    def _eval_set(self, s: _EnvSlot):
        if getattr(self, "_es", None) is None:
            from evaluation.evalset import make_eval_set

            self._es = make_eval_set(s.env, "actor", self.cfg.stages.eval_goals)
        return self._es

    def _rewards(self, s: _EnvSlot, g: torch.Tensor, nav_phase: bool):
        m = self.cfg.memory
        r = np.zeros(len(REWARD_SOURCES), np.float32)
        ms = s.memory.step(g, s.obs, s.t)
        if ms.inserted:
            s.mem_states.append(s.env.unwrapped.state)
        r[SRC["curiosity"]] = curiosity_reward(ms.novelty, m.tau, m.alpha, ms.full)
        r[SRC["ec"]] = ec_reward(ms.novelty, m.alpha, m.beta_ec)
        r[SRC["oracle_coverage"]] = oracle_coverage_reward(s.coverage.visit(s.env.unwrapped.state))
        reached = False
        if nav_phase and s.goal is not None:
            rnet = self.models["rnet"]
            p_goal = float(torch.sigmoid(rnet.logits_from_keys(rnet.query_key(g[None]), s.goal_key[None]))[0])
            r[SRC["sparse_nav"]] = sparse_nav_reward(p_goal, m.tau, m.beta_nav)
            if s.goal_node is not None:
                r[SRC["dense_nav"]] = s.dense(s.memory.graph.shortest_path_length(ms.closest, s.goal_node))
            true_d = s.env.unwrapped.geometry.geodesic(s.env.unwrapped.state, s.goal_state)
            r[SRC["oracle_goal"]] = oracle_goal_reward(true_d)
            s.stats["oracle_goals_reached"] += int(true_d < 1.0)
            # ours decides it has arrived by R; the supervised baseline by the true distance it is trained on
            reached = (true_d < 1.0) if self.cfg.stages.nav_goals == "evalset" else r[SRC["sparse_nav"]] > 0
            s.stats["goals_reached"] += int(reached)
        for k, i in SRC.items():
            s.stats["reward_" + k] += float(r[i])
        return r, reached

    def _chunk_message(self, s: _EnvSlot, last: bool) -> Message:
        b = s.buf
        T = len(b["obs"])
        e = self.cfg.env
        arrays = {
            "obs": np.stack(b["obs"]) if T else np.zeros((0, e.height, e.width, 3), np.uint8),
            "actions": np.asarray(b["action"], np.int64), "logp": np.asarray(b["logp"], np.float32),
            "values": np.asarray(b["value"], np.float32),
            "rewards": np.stack(b["rewards"]) if T else np.zeros((0, len(REWARD_SOURCES)), np.float32),
            "dones": np.asarray(b["done"], bool), "t": np.asarray(b["t"], np.int64),
            "goal_id": np.asarray(b["goal_id"], np.int64),
            "pose": np.stack(b["pose"]) if T else np.zeros((0, 4)),
        }
        meta = {"run": self.run, "actor": self.id, "episode": s.episode, "chunk": s.chunk, "last": last,
                "stage": self.stage, "policy_version": self.versions["navigate" if self.stage == "navigate" else
                                                                     "explore"],
                "sources": list(REWARD_SOURCES), "episode_stats": {}}
        if last:
            feats, steps = s.memory.export()
            arrays["mem"], arrays["mem_step"] = feats, steps
            arrays["last_value"] = np.float32(0.0)
            if s.goal_images:
                arrays["goal_images"] = np.stack(s.goal_images)
            meta["episode_stats"] = {**s.stats, "coverage_m2": s.coverage.m2, "memory_size": s.memory.size,
                                     "graph_edges": len(s.memory.graph.edges()), "steps": s.t}
        s.chunk += 1
        s.buf = _empty_buf()
        return Message("traj", meta, arrays)


def _empty_buf():
    return {k: [] for k in ("obs", "action", "logp", "value", "rewards", "done", "t", "goal_id", "pose")}


def _append(buf, **kw):
    for k, v in kw.items():
        buf[k].append(v)
