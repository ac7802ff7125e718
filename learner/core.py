"""The learner core: takes validated messages, assembles stage-1 walks and PPO batches of whole episodes, masks
stale steps, trains, and returns the messages to broadcast (weights, control). No transport here.

Stages: rnet (collect `n_walks` random walks, train R) -> explore (PPO on the exploration policy) -> navigate (PPO
on the navigation policy, its CNN starting from the exploration CNN) -> done.
"""

from __future__ import annotations

import copy
import json
import os
import time
from collections import defaultdict

import numpy as np
import torch

from selfnav.agent.config import Config
from selfnav.agent.models import build_models, to_arrays
from selfnav.agent.nets import needs_view_features, warm_start_navigation
from selfnav.learner.ppo import RunningMoments, make_optimizer, ppo_update
from selfnav.learner.rnet import TrainingStopped, fit_rnet
from selfnav.protocol.codec import Message, weights_checksum
from selfnav.protocol.schema import NO_PATH, REWARD_INDEX, REWARD_SOURCES
from selfnav.storage.atomic import atomic_save, remove_stale_tmp, trim_jsonl



def _nbytes(part: Message | np.ndarray) -> int:
    """Bytes held by an unfinished part: a walk's frames or an episode's chunk."""
    if isinstance(part, np.ndarray):
        return part.nbytes
    return sum(np.asarray(a).nbytes for a in part.arrays.values())


def _finite(model: torch.nn.Module) -> bool:
    return all(bool(torch.isfinite(v).all()) for v in model.state_dict().values() if v.is_floating_point())


N_ACTIONS = 3
"""The env's actions (forward, turn left, turn right)."""
VALUE_BOUND = 1e6
"""No reward, value, feature or episode statistic of a sound chunk comes near it (3e38 rewards would overflow)."""
LOGP_FLOOR = -50.0
"""Log-probabilities of sampled actions are far above it (a policy assigns e^-50 to no action it samples)."""


def episode_figures(stats: list[dict]) -> dict:
    """A batch's episode figures for its metrics row, from each episode's `episode_stats`: per-episode means
    (coverage, memory size, goals reached, true arrivals, goals set, reward of each source); per goal set, the mean
    true distance to it when it was set; per "reached", the mean true distance then and the share within 1 m (ground
    truth, for people only)."""
    row = {}
    for k in ("coverage_m2", "memory_size", "goals_reached", "oracle_goals_reached", "goals_set"):
        vals = [s.get(k) for s in stats if k in s]
        if vals:
            row[f"episode/{k}"] = float(np.mean(vals))
    arrived = sum(s.get("goals_reached", 0) for s in stats)
    if arrived:
        row["episode/reached_true_m"] = sum(s.get("reached_true_m", 0.0) for s in stats) / arrived
        row["episode/reached_within_1m"] = sum(s.get("reached_within_1m", 0) for s in stats) / arrived
    goals = sum(s.get("goals_set", 0) for s in stats if "goal_true_m" in s)
    if goals:
        row["episode/goal_true_m"] = sum(s["goal_true_m"] for s in stats if "goal_true_m" in s) / goals
    for src in REWARD_SOURCES:
        row[f"reward/{src}"] = float(np.mean([s.get("reward_" + src, 0.0) for s in stats]))
    return row


NAV_INIT_CHECKPOINT_NEEDS = ("stages.nav_init=checkpoint needs --init-from a checkpoint that holds a navigation policy, "
                             "with --init-stage navigate")
"""The error of a run with stages.nav_init=checkpoint and no navigation policy to start from."""


class LearnerCore:
    def __init__(self, cfg: Config, run: str, out: str, seed: int = 0, log=print, device: str | torch.device = "cpu"):
        self.cfg, self.run, self.out, self.log = cfg, run, out, log
        self.seed = seed
        self.device = torch.device(device)
        """Where R trains and PPO updates; weights go out and checkpoints load as CPU arrays either way."""
        torch.manual_seed(seed)
        self.rng = np.random.default_rng(seed)
        self.models = {k: m.to(self.device) for k, m in build_models(cfg).items()}
        self.opt = {}
        for name in ("explore", "navigate"):
            self.opt[name] = make_optimizer(self.models[name].parameters(), cfg.ppo.for_stage(name))
        self.adv_moments = {name: RunningMoments() for name in ("explore", "navigate")}
        """Each stage's advantages so far (ppo.adv_norm = running); checkpointed."""
        self.stage = "rnet"
        self.paused = False
        self.should_stop = lambda: False
        """Asked between R's SGD steps (stage 1 takes minutes); the learner process sets it to its stop event."""
        self.versions = {"rnet": -1, "explore": -1, "navigate": -1}
        self.counters = defaultdict(int)
        self.walk_parts: dict[tuple, list] = {}
        self.walks: list[np.ndarray] = []
        self.partial: dict[tuple, list[Message]] = {}
        self.unfinished_bytes = 0  # of walk_parts and partial together
        self.episodes: list[dict] = []
        self.history: list[dict] = []
        self.metrics_rows = 0  # lines of metrics.jsonl this run has written (a checkpoint keeps the count)
        self.on_row = None  # called with every metrics row (live dashboards)
        self.on_event = None  # called with a line of text at each checkpoint (live dashboards)
        self.on_stage = None  # called with the new stage's name (the learner process sets its torch threads)
        self.actors_alive = 0  # set by the worker that watches liveliness; reported in the rows
        self.steps_by_actor: dict[str, int] = defaultdict(int)  # env steps received from each actor since a row
        self._t_stage = time.time()
        self._steps_at_update = 0
        self._t_update = time.time()
        os.makedirs(os.path.join(out, "checkpoints"), exist_ok=True)

    # --- messages in ----------------------------------------------------------------------------------------------
    def handle(self, msg: Message, key: str | None = None) -> None:
        """A decoded walk or traj chunk, from the key `key` (its last segment names the sender). Chunks that do not
        fit this run are dropped, counted under counters["rejected/<reason>"] and logged at a bounded rate."""
        reason = self.reject_reason(msg, key)
        if reason is not None:
            kind, detail = reason
            n = self.counters[f"rejected/{kind}"] = self.counters[f"rejected/{kind}"] + 1
            if n in (1, 10, 100) or n % 1000 == 0:
                self.log(f"rejected a {msg.type} chunk from {msg.meta.get('actor')!r}: {detail} ({n} {kind} so far)")
            return
        if msg.type == "walk":
            self._on_walk(msg)
        elif msg.type == "traj":
            self._on_traj(msg)

    def reject_reason(self, msg: Message, key: str | None) -> tuple[str, str] | None:
        """Why a structurally valid chunk cannot be used by this run, as (kind, detail), or None: its sender, image
        size, action range, feature width, value bounds and policy version are checked against the run's config."""
        m, a = msg.meta, msg.arrays
        if key is not None and key.rsplit("/", 1)[-1] != m["actor"]:
            return "sender", f"meta.actor {m['actor']!r} is not the sender of {key!r}"
        H, W = self.cfg.env.height, self.cfg.env.width
        for name in ("obs", "goal_images"):
            if name in a and a[name].shape[1:3] != (H, W):
                return "image_size", f"{name} of {a[name].shape[1]}x{a[name].shape[2]}, this run's views are {H}x{W}"
        if a["t"].size and a["t"].min() < 0:
            return "out_of_bounds", "a negative step index"
        if msg.type == "walk":
            return None
        if a["actions"].size and not (0 <= a["actions"].min() and a["actions"].max() < N_ACTIONS):
            return "action_range", f"actions outside 0..{N_ACTIONS - 1}"
        if m["stage"] == "navigate" and needs_view_features(self.models["navigate"]) and a["actions"].size and \
                "feat" not in a:
            return "missing_feat", "no feat (g of each view): this run's navigation policy sees g or its recent views"
        if m["stage"] == "navigate" and self.cfg.ppo.distance_coef > 0 and a["actions"].size and "goal_dist" not in a:
            return "missing_goal_dist", "no goal_dist (each step's distance to its goal): this run has ppo.distance_coef"
        if "goal_dist" in a and a["goal_dist"].size and not ((a["goal_dist"] >= 0) | (a["goal_dist"] == NO_PATH)).all():
            return "out_of_bounds", f"goal_dist below 0 (a distance, {NO_PATH:g} where there is no path)"
        D = self.models["rnet"].feat_dim
        for name in ("mem", "feat", "goal_feats"):
            if name in a and a[name].shape[1] != D:
                return "feature_width", f"{name} of width {a[name].shape[1]}, this run's g gives {D}"
        for name in ("rewards", "values", "last_value", "mem", "feat", "goal_feats"):
            if name in a and a[name].size and np.abs(a[name]).max() > VALUE_BOUND:
                return "out_of_bounds", f"{name} beyond +-{VALUE_BOUND:g}"
        if a["logp"].size and not (a["logp"].max() <= 0 and a["logp"].min() >= LOGP_FLOOR):
            return "out_of_bounds", f"log-probabilities outside [{LOGP_FLOOR:g}, 0]"
        if "mem_step" in a and a["mem_step"].size and a["mem_step"].min() < 0:
            return "out_of_bounds", "a negative memory step"
        if any(abs(v) > VALUE_BOUND for v in m["episode_stats"].values()):
            return "out_of_bounds", f"an episode statistic beyond +-{VALUE_BOUND:g}"
        if m["stage"] in self.versions and m["policy_version"] > max(self.versions[m["stage"]], 0):
            return "future_version", (f"policy version {m['policy_version']} is ahead of this learner's "
                                      f"{self.versions[m['stage']]}")
        return None

    def _on_walk(self, msg: Message):
        if self.stage != "rnet" or len(self.walks) >= self.cfg.rnet.n_walks:
            self.counters["walk_chunks_ignored"] += 1
            return
        key = (msg.meta["actor"], msg.meta["walk"])
        parts = self.walk_parts.setdefault(key, [])
        if msg.meta["chunk"] != len(parts):
            self.counters["walks_incomplete"] += 1  # a chunk went missing: drop the walk, it would mislabel pairs
            self._take_unfinished(self.walk_parts, key)
            return
        parts.append(np.array(msg.arrays["obs"]))
        self._grew(_nbytes(parts[-1]))
        self.counters["env_steps"] += len(msg.arrays["obs"])
        if msg.meta["last"]:
            self.walks.append(np.concatenate(self._take_unfinished(self.walk_parts, key)))

    def _on_traj(self, msg: Message):
        m = msg.meta
        if m["stage"] != self.stage:
            self.counters["chunks_wrong_stage"] += 1
            return
        key = (m["actor"], m["episode"])
        parts = self.partial.setdefault(key, [])
        if m["chunk"] != len(parts):
            self.counters["episodes_incomplete"] += 1
            self._take_unfinished(self.partial, key)
            return
        parts.append(msg)
        self._grew(_nbytes(msg))
        self.counters["env_steps"] += len(msg.arrays["actions"])
        self.steps_by_actor[m["actor"]] += len(msg.arrays["actions"])
        if m["last"]:
            self.episodes.append(self._assemble(self._take_unfinished(self.partial, key)))

    def _take_unfinished(self, store: dict, key) -> list:
        """Remove a walk's frames or an episode's chunks from its store, and from the unfinished byte count."""
        parts = store.pop(key, [])
        self.unfinished_bytes -= sum(_nbytes(p) for p in parts)
        return parts

    def _grew(self, n: int) -> None:
        """Count n more unfinished bytes; past runtime.unfinished_mb, drop the oldest unfinished walks/episodes."""
        self.unfinished_bytes += n
        limit = self.cfg.runtime.unfinished_mb * 2**20
        while self.unfinished_bytes > limit and (self.walk_parts or self.partial):
            store = self.walk_parts if self.walk_parts else self.partial
            self._take_unfinished(store, next(iter(store)))  # dicts keep arrival order: the oldest first
            self.counters["evicted_unfinished"] += 1

    def _assemble(self, chunks: list[Message]) -> dict:
        """One episode from its chunks; each step keeps the policy version that produced it."""
        cat = lambda k: np.concatenate([np.asarray(c.arrays[k]) for c in chunks])  # noqa: E731
        last = chunks[-1]
        ep = {k: cat(k) for k in ("obs", "actions", "logp", "values", "rewards", "dones", "t", "goal_id")}
        stepped = [c for c in chunks if len(c.arrays["actions"])]
        for name in ("feat", "goal_dist"):  # g(x_t) for a policy that sees g; the auxiliary distance's target
            if stepped and all(name in c.arrays for c in stepped):
                ep[name] = np.concatenate([np.asarray(c.arrays[name]) for c in stepped])
        ep["version"] = np.concatenate([np.full(len(c.arrays["actions"]), c.meta["policy_version"]) for c in chunks])
        ep["mem"] = np.array(last.arrays.get("mem", np.zeros((0, self.models["rnet"].feat_dim), np.float32)))
        ep["mem_step"] = np.array(last.arrays.get("mem_step", np.zeros(0, np.int64)))
        if "goal_images" in last.arrays:
            ep["goal_images"] = np.array(last.arrays["goal_images"])
        if "goal_feats" in last.arrays:
            ep["goal_feats"] = np.array(last.arrays["goal_feats"])
        ep["last_value"] = float(last.arrays.get("last_value", 0.0))
        ep["stats"] = last.meta["episode_stats"]
        return ep

    # --- work -----------------------------------------------------------------------------------------------------
    def step(self) -> list[Message]:
        """Advance the stage if its data is in; returns the messages to broadcast."""
        if self.stage == "rnet":
            if len(self.walks) < self.cfg.rnet.n_walks:
                return []
            if not self.paused:
                self.paused = True
                return [self.control()]  # actors stop walking while R trains
            if not self._train_rnet():
                return []
            self.paused = False
            self.versions["explore"] = 0
            self._set_stage("explore")
            return [self.weights("rnet"), self.weights("explore"), self.control()]
        if self.stage in ("explore", "navigate"):
            if len(self.episodes) < self.cfg.ppo.episodes_per_batch:
                return []
            return self._ppo_step()
        return []

    def _train_rnet(self) -> bool:
        """Stage 1's training on the walks received; False if should_stop() cut it short. R is then put back as it
        was before (a checkpoint holds stage rnet with an untrained R, as if the learner had stopped while its actors
        walked): walks are not checkpointed, so a resumed run walks again."""
        r = self.cfg.rnet
        self.log(f"stage rnet: training R on {sum(len(w) for w in self.walks)} frames of {len(self.walks)} walks "
                 f"({r.sampler} sampler)")
        net = self.models["rnet"]
        before = copy.deepcopy(net.state_dict())
        t0 = time.perf_counter()

        def epoch_done(epoch, _net, _opt, stats):  # R's SGD runs for minutes: one line per epoch shows it moving
            elapsed = time.perf_counter() - t0
            self.log(f"stage rnet: epoch {epoch}/{r.epochs}, loss {stats['loss']:.3f}, train accuracy "
                     f"{stats['train_accuracy']:.3f}, {elapsed:.0f} s, about {elapsed / epoch * (r.epochs - epoch):.0f} "
                     f"s left")

        try:
            hist = fit_rnet(net, self.walks, r, self.rng, should_stop=self.should_stop, on_epoch=epoch_done)
        except TrainingStopped as e:
            net.load_state_dict(before)
            net.eval()
            self.log(f"stage rnet: R's training {e}; R is left untrained (walks are not checkpointed: a resumed run "
                     f"walks again)")
            return False
        self.models["rnet"].eval()
        self.versions["rnet"] = 0
        self.walks = []
        row = {"stage": "rnet", "update": 0, "env_steps": self.counters["env_steps"], **{f"rnet/{k}": v for k, v in
                                                                                          hist[-1].items()}}
        self._record(row)
        return True

    def _ppo_step(self) -> list[Message]:
        name = self.stage
        E = self.cfg.ppo.episodes_per_batch
        eps, self.episodes = self.episodes[:E], self.episodes[E:]
        batch, stale = self.make_batch(eps, self.versions[name])
        lag = float(np.mean(np.concatenate([self.versions[name] - np.asarray(e["version"]) for e in eps])))
        batch = {k: v.to(self.device) for k, v in batch.items()}
        self.counters["stale_steps"] += stale
        if not bool(batch["valid"].any()):  # every step too old: no update, no new version
            self.counters["batches_all_stale"] += 1
            self.log(f"stage {name}: a batch of {E} episodes was entirely older than the policy-lag limit; skipped")
            return []
        opt, sched = self.opt[name]
        every = self.cfg.stages.curve_every
        if name == "navigate" and every and self.counters["updates_navigate"] == 0:
            self.save_curve_snapshot()  # the policy before any navigation update
        before = copy.deepcopy((self.models[name].state_dict(), opt.state_dict(), sched.state_dict(),
                                self.adv_moments[name].state()))
        t0 = time.perf_counter()
        stats = ppo_update(self.models[name], opt, sched, batch, self.cfg.ppo.for_stage(name),
                           moments=self.adv_moments[name],
                           reference=self.models["explore"] if name == "navigate" else None)
        update_s = time.perf_counter() - t0
        if not _finite(self.models[name]):  # never published, never checkpointed: back to the weights before it
            self.models[name].load_state_dict(before[0])
            opt.load_state_dict(before[1])
            sched.load_state_dict(before[2])
            self.adv_moments[name] = RunningMoments(*before[3])
            self.counters["updates_discarded_nonfinite"] += 1
            self.log(f"stage {name}: an update made the weights non-finite; discarded "
                     f"({self.counters['updates_discarded_nonfinite']} so far)")
            return []
        self.versions[name] += 1
        self.counters[f"updates_{name}"] += 1
        if name == "navigate" and every and self.counters["updates_navigate"] % every == 0:
            self.save_curve_snapshot()
        now = time.time()
        steps = self.counters["env_steps"]
        dt = max(now - self._t_update, 1e-6)
        row = {"stage": name, "update": self.counters[f"updates_{name}"], "version": self.versions[name],
               "env_steps": steps, "charts/SPS": (steps - self._steps_at_update) / dt,
               "stale_steps": stale, "policy_lag": lag, "time/update_s": update_s, "batch_steps": int(batch["valid"].sum()),
               "actors/alive": self.actors_alive, **stats}
        row.update({f"actors/{who}/steps_per_s": n / dt for who, n in sorted(self.steps_by_actor.items())})
        self.steps_by_actor.clear()
        self._steps_at_update, self._t_update = steps, now
        row.update(episode_figures([e["stats"] for e in eps]))
        row.update({k: v for k, v in self.counters.items() if k.startswith(("rejected/", "dropped/", "evicted_"))})
        self._record(row)
        out = [self.weights(name)]
        target = self.cfg.stages.explore_updates if name == "explore" else self.cfg.stages.navigate_updates
        if self.counters[f"updates_{name}"] % self.cfg.runtime.checkpoint_every == 0:
            self.save_checkpoint()
        if self.counters[f"updates_{name}"] >= target:
            if name == "explore" and self.cfg.stages.navigate_updates > 0:
                self._start_navigate()
                out += [self.weights("navigate")]
            else:
                self._set_stage("done")
            out.append(self.control())
        return out

    def _start_navigate(self, checkpoint: dict | None = None):
        """checkpoint: the --init-from checkpoint, whose navigation policy stages.nav_init=checkpoint takes."""
        nav, exp = self.models["navigate"], self.models["explore"]
        if self.cfg.stages.nav_init == "checkpoint":
            if checkpoint is None or checkpoint["versions"].get("navigate", -1) < 0:
                raise ValueError(NAV_INIT_CHECKPOINT_NEEDS)
            nav.load_state_dict(checkpoint["models"]["navigate"])  # (mis-shaped or missing tensors raise)
            self.log("stage navigate: the navigation policy starts as the --init-from checkpoint's")
        else:
            parts = warm_start_navigation(nav, exp, whole=self.cfg.stages.nav_init == "explore")
            if getattr(nav, "reach", None) is not None:  # policy.goal_reach: R's f, as trained, frozen into the policy
                nav.reach.load_from(self.models["rnet"])
                parts.append("R's f (frozen: policy.goal_reach)")
            self.log(f"stage navigate: the navigation policy starts with the exploration policy's {', '.join(parts)}")
        self.versions["navigate"] = 0
        self._set_stage("navigate")

    def init_from(self, path: str, stage: str) -> None:
        """Start at `stage` (explore or navigate) with the earlier stages' models taken from a checkpoint of another
        run: R for explore; R and the exploration policy for navigate. (`selfnav reproduce` shares them.)"""
        ck = torch.load(path, weights_only=True, map_location="cpu")
        need = {"explore": ["rnet"], "navigate": ["rnet", "explore"]}[stage]
        for name in need:
            if ck["versions"].get(name, -1) < 0:
                raise ValueError(f"{path} holds no trained {name}")
            self.models[name].load_state_dict(ck["models"][name])
            self.versions[name] = ck["versions"][name]
        self.models["rnet"].eval()
        self.log(f"initialised {need} from {path}")
        if stage == "explore":
            self.versions["explore"] = 0
            self._set_stage("explore")
        else:
            self._start_navigate(ck)

    def reward_weights(self, stage: str) -> np.ndarray:
        w = np.zeros(len(REWARD_SOURCES), np.float32)
        st = self.cfg.stages
        for src in ([st.explore_reward] if stage == "explore" else list(st.navigate_rewards)):
            w[REWARD_INDEX[src]] = 1.0
        return w

    def make_batch(self, eps: list[dict], version: int) -> tuple[dict, int]:
        """Whole episodes -> padded tensors (layout in learner.ppo). Steps from policies older than
        version - max_policy_lag, and padding, get valid = False. An episode cut by the time limit (its last step not
        done) has the actor's V(x_T) folded into its last reward, r + gamma V(x_T), and that step marked done: in GAE
        this is the bootstrapped delta, and padding after it cannot leak in. Returns (batch, number of stale
        steps)."""
        E, T = len(eps), max(len(e["actions"]) for e in eps)
        J = max(1, max(len(e["mem_step"]) for e in eps))
        w = self.reward_weights(self.stage)
        e0 = eps[0]
        b = {"obs": torch.zeros((E, T, *e0["obs"].shape[1:]), dtype=torch.uint8),
             "actions": torch.zeros(E, T, dtype=torch.long), "logp": torch.zeros(E, T), "values": torch.zeros(E, T),
             "rewards": torch.zeros(E, T), "dones": torch.ones(E, T, dtype=torch.bool),
             "valid": torch.zeros(E, T, dtype=torch.bool), "t": torch.zeros(E, T, dtype=torch.long),
             "mem": torch.zeros(E, J, e0["mem"].shape[1] if e0["mem"].ndim == 2 else 1),
             "mem_step": torch.full((E, J), -1, dtype=torch.long)}
        nav = "goal_images" in e0
        # g features for policies that see them (policy.see_g) or attend to their recent views
        # (policy.recent_views): every step's g(x_t), every goal's g(x*)
        recent = getattr(self.models["navigate"], "recent_views", 0) > 0
        feats = needs_view_features(self.models["navigate"]) and nav and all("feat" in e for e in eps)
        if feats:
            b["feat"] = torch.zeros(E, T, e0["feat"].shape[1])
        if recent and nav:
            b["recent_step"] = torch.full((E, T), -1, dtype=torch.long)
        if nav and all("goal_dist" in e for e in eps):  # padding: no path, left out of the loss
            b["goal_dist"] = torch.full((E, T), float(NO_PATH))
        if nav:
            G = max(len(e["goal_images"]) for e in eps)
            b["goal_images"] = torch.zeros((E, G, *e0["goal_images"].shape[1:]), dtype=torch.uint8)
            b["goal_id"] = torch.zeros(E, T, dtype=torch.long)
            if feats:
                b["goal_feats"] = torch.zeros(E, G, e0["feat"].shape[1])
        stale = 0
        for i, e in enumerate(eps):
            n, j = len(e["actions"]), len(e["mem_step"])
            b["obs"][i, :n] = torch.from_numpy(e["obs"])
            b["actions"][i, :n] = torch.from_numpy(e["actions"])
            b["logp"][i, :n] = torch.from_numpy(e["logp"])
            b["values"][i, :n] = torch.from_numpy(e["values"])
            b["rewards"][i, :n] = torch.from_numpy(e["rewards"] @ w)
            b["dones"][i, :n] = torch.from_numpy(e["dones"])
            if not e["dones"][n - 1]:  # cut by the time limit: bootstrap r + gamma V(x_T), then close the window
                b["rewards"][i, n - 1] += self.cfg.ppo.for_stage(self.stage).gamma * e.get("last_value", 0.0)
                b["dones"][i, n - 1] = True
            fresh = e["version"] >= version - self.cfg.ppo.max_policy_lag
            stale += int((~fresh).sum())
            b["valid"][i, :n] = torch.from_numpy(fresh)
            b["t"][i, :n] = torch.from_numpy(e["t"])
            if j:
                b["mem"][i, :j] = torch.from_numpy(e["mem"])
                b["mem_step"][i, :j] = torch.from_numpy(e["mem_step"])
            if feats:
                b["feat"][i, :n] = torch.from_numpy(e["feat"])
            if "goal_dist" in b:
                b["goal_dist"][i, :n] = torch.from_numpy(e["goal_dist"])
            if "recent_step" in b:
                b["recent_step"][i, :n] = b["t"][i, :n]
            if nav:
                g = len(e["goal_images"])
                b["goal_images"][i, :g] = torch.from_numpy(e["goal_images"])
                if feats:
                    b["goal_feats"][i, :g] = torch.from_numpy(e["goal_feats"])
                b["goal_id"][i, :n] = torch.from_numpy(np.maximum(e["goal_id"], 0))
        return b, stale

    # --- messages out ---------------------------------------------------------------------------------------------
    def weights(self, name: str) -> Message:
        arrays = to_arrays(self.models[name])
        return Message("weights", {"run": self.run, "model": name, "version": self.versions[name],
                                   "checksum": weights_checksum(arrays)}, arrays)

    def control(self) -> Message:
        self.counters["control_seq"] += 1
        cmd = "stop" if self.stage == "done" else ("pause" if self.paused else "run")
        return Message("control", {"run": self.run, "stage": self.stage, "command": cmd,
                                   "seq": self.counters["control_seq"], "versions": dict(self.versions)})

    def current_weights(self) -> list[Message]:
        return [self.weights(n) for n, v in self.versions.items() if v >= 0]

    # --- bookkeeping ----------------------------------------------------------------------------------------------
    def _set_stage(self, stage: str):
        self.log(f"stage {self.stage} -> {stage} after {time.time() - self._t_stage:.0f} s")
        self.stage = stage
        self._t_stage = time.time()
        if self.on_stage is not None:
            self.on_stage(stage)
        self.episodes, self.partial = [], {}
        self.unfinished_bytes = sum(_nbytes(f) for parts in self.walk_parts.values() for f in parts)
        self.save_checkpoint(tag=f"stage_{stage}")

    def _record(self, row: dict):
        # non-finite numbers become null, so metrics.jsonl stays strict JSON
        row = {"time": time.time(), **{k: (None if isinstance(v, float) and not np.isfinite(v) else v)
                                       for k, v in row.items()}}
        self.history.append(row)
        if self.on_row is not None:
            self.on_row(row)
        with open(os.path.join(self.out, "metrics.jsonl"), "a") as f:
            f.write(json.dumps(row) + "\n")
        self.metrics_rows += 1

    def state_dict(self) -> dict:
        return {"stage": self.stage, "versions": dict(self.versions), "counters": dict(self.counters),
                "models": {k: m.state_dict() for k, m in self.models.items()},
                "optim": {k: (o.state_dict(), s.state_dict()) for k, (o, s) in self.opt.items()},
                "adv_moments": {k: list(m.state()) for k, m in self.adv_moments.items()},
                "rng": self.rng.bit_generator.state, "torch_rng": torch.get_rng_state(), "config": self.cfg.to_dict(),
                "metrics_rows": self.metrics_rows}

    def save_checkpoint(self, tag: str | None = None):
        bad = [k for k, m in self.models.items() if not _finite(m)]
        if bad:  # (an update that would do this is discarded: this guards every other way in)
            self.log(f"checkpoint not written: non-finite weights in {bad}")
            return
        sd = self.state_dict()
        atomic_save(sd, os.path.join(self.out, "checkpoints", "latest.pt"))
        if tag:
            atomic_save(sd, os.path.join(self.out, "checkpoints", f"{tag}.pt"))
        if self.on_event is not None:
            self.on_event(f"checkpoint {tag or 'latest'}: stage {self.stage}, versions {self.versions}, "
                          f"{self.counters['env_steps']} env steps")

    def save_curve_snapshot(self):
        """The models now, for a learning curve's evaluation: checkpoints/curve_<navigation update>.pt (the same
        layout as a checkpoint, without the optimiser)."""
        sd = {"models": {k: m.state_dict() for k, m in self.models.items()}, "versions": dict(self.versions),
              "config": self.cfg.to_dict(), "update": self.counters["updates_navigate"]}
        atomic_save(sd, os.path.join(self.out, "checkpoints", f"curve_{self.counters['updates_navigate']:05d}.pt"))

    def _forget_after_checkpoint(self, rows: int | None) -> None:
        """After a hard kill: the metrics rows written after the checkpoint (their updates are redone) move to
        metrics.orphaned.jsonl, and temporary files of interrupted checkpoint writes are deleted."""
        if rows is not None:  # (checkpoints written before the count was kept: rows unchecked)
            moved = trim_jsonl(os.path.join(self.out, "metrics.jsonl"), rows,
                               os.path.join(self.out, "metrics.orphaned.jsonl"))
            if moved:
                self.log(f"resume: {moved} metrics rows written after the checkpoint moved to metrics.orphaned.jsonl")
            self.metrics_rows = rows
        for folder in (self.out, os.path.join(self.out, "checkpoints")):
            for name in remove_stale_tmp(folder):
                self.log(f"resume: removed {name}, left by an interrupted write")

    def load_checkpoint(self, path: str):
        ck = torch.load(path, weights_only=True, map_location="cpu")
        self.stage, self.versions = ck["stage"], dict(ck["versions"])
        self.counters = defaultdict(int, ck["counters"])
        for k, m in self.models.items():
            m.load_state_dict(ck["models"][k])
        for k, (o, s) in self.opt.items():
            o.load_state_dict(ck["optim"][k][0])
            s.load_state_dict(ck["optim"][k][1])
        for k, state in ck.get("adv_moments", {}).items():  # (checkpoints before ppo.adv_norm: fresh moments)
            self.adv_moments[k] = RunningMoments(*state)
        self.rng.bit_generator.state = ck["rng"]
        torch.set_rng_state(ck["torch_rng"])
        self._forget_after_checkpoint(ck.get("metrics_rows"))
        self.paused = False
        self.walks, self.walk_parts, self.partial, self.episodes = [], {}, {}, []
        self.unfinished_bytes = 0
