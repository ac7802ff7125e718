"""Goal-conditioned cloning of the explorer's walks (session 46): does pretraining the navigation policy on
(x_t, x_{t+k}, a_t) triples, from exploration episodes of a run's own explorer, teach it to compare a view with a
goal view, which 50 PPO updates do not (session 45)? Self-supervised: the explorer's walks and their own later
views, no position and no reward. The label is the action the explorer took at x_t on its way to x_{t+k}, k drawn
from 1..horizon (GCSL's relabelling, without its iterations; --relabel raw), or the first action of that walk with
its loops erased, k its erased length (--relabel loop_erased, `LoopErasedPairs`).

    python docs/results/nav_dev_h2/gcbc.py collect BASE_RUN --episodes 50 --seed 0 --out W.npz
    python docs/results/nav_dev_h2/gcbc.py train BASE_RUN --walks W.npz [--walks W2.npz] --out RUN
        [--relabel raw|loop_erased] [--horizon 15] [--curriculum] [--steps 3000] [--batch 128] [--lr 3e-4]
        [--set SECTION.FIELD=VALUE ...]

`train` writes RUN as a finished run (config.json, house.json, checkpoints/final.pt with R and the explorer of
BASE_RUN and the cloned navigation policy), which entrance_trials.py judges as it is and `selfnav train --init-from
RUN/checkpoints/final.pt --set stages.nav_init=checkpoint` fine-tunes; RUN/gcbc.json holds the held-out action
accuracy along training with each triple's own goal view and with another triple's (the goal-use control).

    python docs/results/nav_dev_h2/gcbc.py table RUN/gcbc.json ...   # the last held-out figures, as a table
    python docs/results/nav_dev_h2/gcbc.py stats W.npz ...            # forward steps, blocked ones, repeated views
"""

from __future__ import annotations

import argparse
import array
import hashlib
import json
import os
import sys
import time

import numpy as np
import torch
import torch.nn.functional as F

from selfnav.agent.config import apply_overrides
from selfnav.agent.models import build_models
from selfnav.agent.nets import takes_g, warm_start_navigation
from selfnav.evaluation.agents import PolicyAgent, RandomAgent, run_house
from selfnav.evaluation.run_eval import agent_cfg, eval_env


def collect(a) -> None:
    """--episodes exploration episodes of BASE_RUN's explorer (--random: of random actions) from the entrance (the
    exploration stage's episode length), their views [N, L+1, H, W, 3] and actions [N, L]."""
    cfg = agent_cfg(a.base)
    house, L = run_house(a.base), cfg.ppo.episode_len
    env = eval_env(house, cfg)
    agent = RandomAgent(a.seed) if a.random else PolicyAgent.from_run(a.base, seed=a.seed)
    views, actions = [], []
    t0 = time.time()
    for i in range(a.episodes):
        obs, _ = env.reset(seed=10_000 * a.seed + i)
        agent.reset()
        ep_v, ep_a = [obs], []
        for t in range(L):
            act = agent.act(obs, t)
            obs, *_ = env.step(act)
            ep_v.append(obs)
            ep_a.append(act)
        views.append(np.stack(ep_v))
        actions.append(np.asarray(ep_a, np.int64))
        print(f"episode {i + 1}/{a.episodes}, {time.time() - t0:.0f} s", file=sys.stderr, flush=True)
    np.savez(a.out, views=np.stack(views), actions=np.stack(actions), house=str(house), base=a.base)


class RawPairs:
    """Triples (episode, t, t + k) with k uniform in 1..h, within an episode; the label is the explorer's action at t
    (GCSL's relabelling)."""

    def __init__(self, views, actions, window: int = 0):
        self.views, self.actions = views, actions

    def sample(self, rng, n: int, h: int):
        """(e, t, goal step, label, k): n triples whose k is at most h."""
        N, L = self.actions.shape
        e, t, k = rng.integers(0, N, n), rng.integers(0, L, n), rng.integers(1, h + 1, n)
        g = np.minimum(t + k, L)
        return e, t, g, self.actions[e, t], g - t


def view_ids(views) -> np.ndarray:
    """[N, L + 1] ids, equal for byte-identical views within an episode (the simulator is deterministic: a view
    recurs exactly when the agent stands again where and as it stood)."""
    ids = np.zeros(views.shape[:2], np.int64)
    for e in range(len(views)):
        seen: dict[bytes, int] = {}
        for t in range(views.shape[1]):
            ids[e, t] = seen.setdefault(hashlib.blake2b(views[e, t].tobytes(), digest_size=16).digest(), len(seen))
    return ids


class LoopErasedPairs:
    """Triples (episode, t, u) whose walk from t to u, with its loops erased (a view seen again on the way cuts the
    path back to its first visit; a blocked step is a loop of one), is k = 1..horizon steps long, u - t <= window;
    the label is the first action of that erased path: the action the walk took when it left x_t for the last time
    before u. Self-supervised: it needs only the views and the actions."""

    def __init__(self, views, actions, window: int, horizon: int = 40):
        self.views = views
        ids, (N, L) = view_ids(views), actions.shape
        cols = {c: array.array("i") for c in "etufk"}
        for e in range(N):
            for t in range(L):
                stack, pos, first = [ids[e, t]], {ids[e, t]: 0}, -1
                for u in range(t + 1, min(L, t + window) + 1):
                    if len(stack) == 1:  # leaving x_t (again): the erased path's first action
                        first = actions[e, u - 1]
                    v = ids[e, u]
                    if v in pos:  # a loop: back to v's place on the path
                        for w in stack[pos[v] + 1:]:
                            del pos[w]
                        del stack[pos[v] + 1:]
                    else:
                        pos[v] = len(stack)
                        stack.append(v)
                    if 1 <= len(stack) - 1 <= horizon:
                        for c, x in zip("etufk", (e, t, u, first, len(stack) - 1)):
                            cols[c].append(int(x))
        rows = {c: np.frombuffer(cols[c], np.int32) for c in cols}
        order = np.argsort(rows["k"], kind="stable")
        self.rows = {c: r[order] for c, r in rows.items()}

    def sample(self, rng, n: int, h: int):
        """(e, t, goal step, label, k): n triples drawn uniformly from those whose k is at most h."""
        top = int(np.searchsorted(self.rows["k"], h, side="right"))
        i = rng.integers(0, top, n)
        r = self.rows
        return r["e"][i], r["t"][i], r["u"][i], r["f"][i].astype(np.int64), r["k"][i]


RELABEL = {"raw": RawPairs, "loop_erased": LoopErasedPairs}


def logits_of(nav, rnet, obs, goal):
    """The navigation policy's logits for views obs [B, H, W, 3] with goal views goal [B, H, W, 3]."""
    feat = goal_feat = None
    if takes_g(nav):
        with torch.no_grad():
            feat, goal_feat = rnet.embed(obs)[:, None], rnet.embed(goal)[:, None]
    logits, _ = nav(obs[:, None], goal=goal[:, None], feat=feat, goal_feat=goal_feat)
    return logits[:, 0]


BUCKETS = ((1, 1), (2, 5), (6, 15), (16, 40))
"""Ranges of k over which held_out also reports the accuracy."""


@torch.no_grad()
def held_out(nav, rnet, pairs, horizon: int, n: int = 2000) -> dict:
    """Action accuracy on n fixed held-out triples with their own goal views and with the goal views of other
    triples (shifted by one), over all of them and per range of k (BUCKETS, as 'own_1-1'...), and the share of the
    commonest label (what a goal-blind policy can reach)."""
    e, t, g, label, k = pairs.sample(np.random.default_rng(123), n, horizon)
    views = pairs.views
    obs, goal, act = torch.from_numpy(views[e, t]), torch.from_numpy(views[e, g]), torch.from_numpy(label)
    nav.eval()
    out = {}
    for name, gv in (("own", goal), ("wrong", goal.roll(1, 0))):
        pred = torch.cat([logits_of(nav, rnet, obs[i:i + 500], gv[i:i + 500]).argmax(-1) for i in range(0, n, 500)])
        hit = (pred == act).numpy()
        out[name] = float(hit.mean())
        for lo, hi in BUCKETS:
            sel = (k >= lo) & (k <= hi)
            if sel.any():
                out[f"{name}_{lo}-{hi}"] = round(float(hit[sel].mean()), 4)
    out["commonest"] = float(np.bincount(label, minlength=3).max() / n)
    nav.train()
    return out


def horizon_at(step: int, steps: int, horizon: int, curriculum: bool) -> int:
    """The largest k at a training step: horizon; with curriculum, growing from 1 to horizon over the first half."""
    return horizon if not curriculum else 1 + round((horizon - 1) * min(1.0, 2 * step / steps))


def train(a) -> None:
    torch.manual_seed(a.seed)
    cfg = apply_overrides(agent_cfg(a.base), a.set or [])
    ck = torch.load(os.path.join(a.base, "checkpoints", "final.pt"), weights_only=True, map_location="cpu")
    models = build_models(cfg)
    for name in ("rnet", "explore"):
        models[name].load_state_dict(ck["models"][name])
    rnet, nav = models["rnet"].eval(), models["navigate"]
    warm_start_navigation(nav, models["explore"], whole=False)  # the CNN, as stages.nav_init=cnn starts it
    data = [np.load(w) for w in a.walks]
    views = np.concatenate([d["views"] for d in data])
    actions = np.concatenate([d["actions"] for d in data])
    n_test = max(1, len(views) // 10)  # the last tenth of the episodes is held out
    make = RELABEL[a.relabel]
    train_pairs = make(views[:-n_test], actions[:-n_test], a.window, a.horizon)
    test_pairs = make(views[-n_test:], actions[-n_test:], a.window, a.horizon)
    opt = torch.optim.Adam([p for n, p in nav.named_parameters() if not n.startswith(("v.", "reach."))], lr=a.lr)
    rng = np.random.default_rng(a.seed)
    curve = [{"step": 0, **held_out(nav, rnet, test_pairs, a.horizon)}]
    print(json.dumps(curve[-1]), file=sys.stderr, flush=True)
    t0, losses = time.time(), []
    nav.train()
    for step in range(1, a.steps + 1):
        e, t, g, label, _ = train_pairs.sample(rng, a.batch, horizon_at(step, a.steps, a.horizon, a.curriculum))
        v = train_pairs.views
        logits = logits_of(nav, rnet, torch.from_numpy(v[e, t]), torch.from_numpy(v[e, g]))
        loss = F.cross_entropy(logits, torch.from_numpy(label))
        opt.zero_grad()
        loss.backward()
        opt.step()
        losses.append(loss.item())
        if step % a.every == 0 or step == a.steps:
            curve.append({"step": step, "loss": float(np.mean(losses[-a.every:])),
                          **held_out(nav, rnet, test_pairs, a.horizon), "seconds": round(time.time() - t0, 1)})
            print(json.dumps(curve[-1]), file=sys.stderr, flush=True)
    os.makedirs(os.path.join(a.out, "checkpoints"), exist_ok=True)
    versions = dict(ck["versions"], navigate=0)
    torch.save({"models": {k: m.state_dict() for k, m in models.items()}, "versions": versions,
                "config": cfg.to_dict()}, os.path.join(a.out, "checkpoints", "final.pt"))
    with open(os.path.join(a.out, "config.json"), "w") as f:
        json.dump(cfg.to_dict(), f, indent=1)
    with open(os.path.join(a.out, "house.json"), "w") as f:
        json.dump({"house": run_house(a.base)}, f)
    with open(os.path.join(a.out, "gcbc.json"), "w") as f:
        json.dump({"base": a.base, "walks": a.walks, "episodes": len(views), "held_out_episodes": n_test,
                   "relabel": a.relabel, "window": a.window, "horizon": a.horizon, "curriculum": a.curriculum,
                   "steps": a.steps, "batch": a.batch, "lr": a.lr, "seed": a.seed, "overrides": a.set or [],
                   "curve": curve}, f, indent=1)


def stats(a) -> None:
    """What the walks of each file do: the share of forward steps (action 0), of those that left the view as it
    was (blocked), of views that repeat an earlier view of their episode, and the distinct views per episode."""
    print("| walks | episodes | forward % | forward steps blocked % | views seen before in the episode % | "
          "distinct views per episode |")
    print("|---|---|---|---|---|---|")
    for path in a.walks:
        d = np.load(path)
        views, actions = d["views"][:a.episodes], d["actions"][:a.episodes]
        ids = view_ids(views)
        distinct = np.array([len(np.unique(row)) for row in ids])
        blocked = (views[:, 1:] == views[:, :-1]).all(axis=(2, 3, 4))
        fwd = actions == 0
        print(f"| {os.path.basename(path)} | {len(views)} | {100 * fwd.mean():.1f} | {100 * blocked[fwd].mean():.1f} | "
              f"{100 * (1 - distinct.sum() / ids.size):.1f} | {distinct.mean():.1f} |")


def table(a) -> None:
    """A markdown row per cloning (its gcbc.json, or RUN/gcbc.json): the held-out accuracy at its last step, with
    the own goal views and with wrong ones, over all triples and per range of k."""
    cols = ["all"] + [f"{lo}-{hi}" for lo, hi in BUCKETS]
    print("| cloning | relabel | horizon | steps | commonest | " + " | ".join(f"k {c}, own / wrong" if c != "all"
                                                                         else "all, own / wrong" for c in cols) + " |")
    print("|---" * (5 + len(cols)) + "|")
    for path in a.files:
        d = json.load(open(path if path.endswith(".json") else os.path.join(path, "gcbc.json")))
        last = d["curve"][-1]
        cells = []
        for c in cols:
            own, wrong = (last.get(n if c == "all" else f"{n}_{c}") for n in ("own", "wrong"))
            cells.append("" if own is None else f"{100 * own:.1f} / {100 * wrong:.1f}")
        h = f"{d['horizon']}{' (grown)' if d.get('curriculum') else ''}"
        name = os.path.basename(path).removesuffix(".json")
        print(f"| {name} | {d.get('relabel', 'raw')} | {h} | {d['steps']} | {100 * last['commonest']:.1f} | "
              + " | ".join(cells) + " |")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    c = sub.add_parser("collect", help="record exploration episodes of a run's explorer")
    c.add_argument("base")
    c.add_argument("--episodes", type=int, default=50)
    c.add_argument("--seed", type=int, default=0)
    c.add_argument("--out", required=True)
    c.add_argument("--random", action="store_true", help="random actions instead of the explorer's")
    t = sub.add_parser("train", help="clone the walks into a goal-conditioned navigation policy")
    t.add_argument("base")
    t.add_argument("--walks", action="append", required=True)
    t.add_argument("--out", required=True)
    t.add_argument("--horizon", type=int, default=15)
    t.add_argument("--steps", type=int, default=3000)
    t.add_argument("--batch", type=int, default=128)
    t.add_argument("--lr", type=float, default=3e-4)
    t.add_argument("--relabel", choices=sorted(RELABEL), default="raw",
                   help="raw: the explorer's action at t, k = u - t; loop_erased: the first action of the walk "
                        "from t to u with its loops erased, k its length (LoopErasedPairs)")
    t.add_argument("--window", type=int, default=60, help="loop_erased: the longest walk (u - t) it looks along")
    t.add_argument("--curriculum", action="store_true",
                   help="grow the largest k from 1 (the views' inverse dynamics) to --horizon over the first half")
    t.add_argument("--every", type=int, default=250, help="steps between held-out measurements")
    t.add_argument("--seed", type=int, default=0)
    t.add_argument("--set", action="append", help="a config override for the navigation policy (repeatable)")
    b = sub.add_parser("table", help="print the held-out accuracies of clonings as a markdown table")
    b.add_argument("files", nargs="+", help="gcbc.json files or run folders")
    w = sub.add_parser("stats", help="what walk files' episodes do (forward steps, blocked ones, repeated views)")
    w.add_argument("walks", nargs="+")
    w.add_argument("--episodes", type=int, default=20, help="the first N episodes of each file")
    a = ap.parse_args(argv)
    if a.cmd in ("table", "stats"):
        (table if a.cmd == "table" else stats)(a)
        return 0
    torch.set_num_threads(int(os.environ.get("OMP_NUM_THREADS", "1")))
    (collect if a.cmd == "collect" else train)(a)
    return 0


if __name__ == "__main__":
    sys.exit(main())
