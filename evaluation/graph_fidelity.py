"""`selfnav graph RUN`: how well the memory graph G_t measures distance, the quantity behind the dense reward (eq. 7).

After an exploration episode of the run's agent (the evaluation's `nav_explore_steps` steps from the entrance), each
SMB entry is placed where the agent stood when it entered. Measured against the simulator's geodesic distances:

- `spearman`: rank correlation of the graph distance l(i -> j) (edges, directed) and the geodesic distance (m) over
  entry pairs the graph connects (1 = the graph orders distances as the house does);
- `connected`: the fraction of ordered entry pairs with a directed path;
- `edge_m`: geodesic length of the graph's edges (median, 90th percentile);
- `entry_xy`: where each entry was seen;
- `localisation_m`: geodesic distance between the agent and its closest entry p_t at the steps that added no entry
  (median, 90th percentile), and `localisation_far`: the fraction of those steps with p_t more than 3 m away.
"""

from __future__ import annotations

import numpy as np
from scipy.stats import rankdata

from selfnav.evaluation.agents import PolicyAgent, run_house
from selfnav.evaluation.run_eval import eval_env
from selfnav.sim.geometry import HouseGeometry

FAR_M = 3.0


def spearman(a, b) -> float | None:
    """Spearman's rank correlation (ties at their mean rank); None with fewer than 3 pairs or a constant side."""
    if len(a) < 3:
        return None
    ra, rb = rankdata(a), rankdata(b)
    if ra.std() == 0 or rb.std() == 0:
        return None
    return float(np.corrcoef(ra, rb)[0, 1])


def graph_distances(graph) -> np.ndarray:
    """L[i, j] = directed shortest-path length (edges) from entry i to entry j; inf without a path."""
    n = len(graph.out)
    return np.stack([graph.distances_to(j) for j in range(n)], axis=1) if n else np.zeros((0, 0))


def fidelity(L: np.ndarray, D: np.ndarray) -> dict:
    """Graph distances L against geodesic distances D (both [J, J]), over ordered pairs i != j."""
    off = ~np.eye(len(L), dtype=bool)
    fin = off & np.isfinite(L) & np.isfinite(D)
    return {"connected": float(np.isfinite(L[off]).mean()) if off.any() else None,
            "spearman": spearman(L[fin], D[fin]),
            "m_per_edge": float(np.median(D[fin] / L[fin])) if fin.any() else None}


def _quantiles(xs) -> dict:
    xs = np.asarray([x for x in xs if np.isfinite(x)])
    if not len(xs):
        return {"median": None, "p90": None}
    return {"median": float(np.median(xs)), "p90": float(np.percentile(xs, 90))}


def explore_graph(env, agent, steps: int, seed: int = 0) -> dict:
    """One exploration episode of a `PolicyAgent`; its memory graph measured against the house's geometry."""
    base = env.unwrapped
    geo: HouseGeometry = base.geometry
    mem = agent.memory
    obs, _ = env.reset(seed=seed)
    agent.reset()
    where, loc = [], []
    for t in range(steps):
        before, state = mem.size, base.state
        action = agent.act(obs, t)  # x_t enters the SMB (or not) here, before the step
        if mem.size > before:
            where.append(state)
        else:
            loc.append(geo.geodesic(state, where[mem.prev_closest]))
        obs, *_ = env.step(action)
    J = mem.size
    D = np.array([[geo.geodesic(where[i], where[j]) for j in range(J)] for i in range(J)]).reshape(J, J)
    edges = [geo.geodesic(where[a], where[b]) for a, b in mem.graph.edges()]
    return {"entries": J, "edges": len(edges), "entry_xy": [[s.x, s.y] for s in where],
            **fidelity(graph_distances(mem.graph), D),
            "edge_m": _quantiles(edges), "localisation_m": _quantiles(loc),
            "localisation_far": float(np.mean(np.asarray(loc) > FAR_M)) if loc else None}


def graph_report(run: str, episodes: int = 3, seed: int = 0, steps: int | None = None,
                 tau: float | None = None) -> dict:
    """`explore_graph` over `episodes` episodes of a trained run, and their means: `steps` each (default the run's
    stages.nav_explore_steps), with the SMB's insertion threshold `tau` in place of the run's memory.tau when given
    (at this evaluation only: how a denser or sparser memory would map the house)."""
    agent = PolicyAgent.from_run(run, seed=seed)
    steps = agent.cfg.stages.nav_explore_steps if steps is None else steps
    if tau is not None:
        agent.memory.tau = tau
    env = eval_env(run_house(run), agent.cfg)
    try:
        eps = [explore_graph(env, agent, steps, seed=seed + k) for k in range(episodes)]
    finally:
        env.close()

    def mean(get):
        vals = [v for v in map(get, eps) if v is not None]
        return float(np.mean(vals)) if vals else None

    summary = {k: mean(lambda e, k=k: e[k]) for k in ("entries", "edges", "connected", "spearman", "m_per_edge",
                                                      "localisation_far")}
    summary["edge_m_median"] = mean(lambda e: e["edge_m"]["median"])
    summary["localisation_m_median"] = mean(lambda e: e["localisation_m"]["median"])
    return {"run": run, "steps": steps, "tau": agent.memory.tau, "episodes": eps, "mean": summary}


def format_graph_report(res: dict) -> str:
    """`graph_report`'s means as text."""
    m = res["mean"]

    def fmt(v, f):
        return "n/a" if v is None else format(v, f)

    return (f"{res['run']}: {res['steps']} exploration steps at tau {res['tau']:g}, mean of {len(res['episodes'])} "
            f"episodes\n"
            f"  SMB entries {fmt(m['entries'], '.1f')}, graph edges {fmt(m['edges'], '.1f')}, "
            f"connected pairs {fmt(m['connected'], '.0%')}\n"
            f"  Spearman(graph edges, geodesic m) {fmt(m['spearman'], '.2f')}, {fmt(m['m_per_edge'], '.2f')} m per "
            f"edge (median); edges {fmt(m['edge_m_median'], '.2f')} m long (median)\n"
            f"  localisation: p_t {fmt(m['localisation_m_median'], '.2f')} m from the agent (median), "
            f"over 3 m at {fmt(m['localisation_far'], '.1%')} of steps")
