"""How good a waypoint run's waypoints are at evaluation (policy.waypoint_ahead, session 30):
python docs/results/nav_dev_h2/waypoints.py RUN EVAL_SET N_GOALS

Runs the evaluation protocol on the first N_GOALS goals of EVAL_SET with RUN's agent, and measures from the truth,
which the agent never sees: where the goal's anchor (the SMB entry R localises the goal view at) was seen against
where the goal was (geodesic m), how far the goal was from the nearest place any SMB entry was seen (what the
best anchor could be), and, at each navigation step, whether the policy was shown a waypoint (an entry
other than the anchor, on a graph path) or the goal's own view, and how far that waypoint's entry was. Prints JSON."""

import json
import sys

import numpy as np

from selfnav.evaluation.agents import PolicyAgent, run_house
from selfnav.evaluation.episodes import navigation_eval
from selfnav.evaluation.run_eval import agent_cfg, eval_env
from selfnav.sim.evalset import EvalSet


class Probe:
    """The run's agent, with the truth of each step noted beside it."""

    def __init__(self, agent, env, es):
        self.agent, self.base, self.es = agent, env.unwrapped, es
        self.anchor_m, self.nearest_m, self.path_found, self.waypoint_m, self.shown = [], [], [], [], []

    def reset(self):
        self.agent.reset()
        self.states, self.goal = [], None

    def _entry_state(self, j):
        return self.states[int(self.agent.memory.steps[j])]

    def act(self, obs, t, goal_view=None):
        self.states.append(self.base.state)  # where x_t was seen (index t)
        action = self.agent.act(obs, t, goal_view)
        if goal_view is None:
            return action
        geo, memory = self.base.geometry, self.agent.memory
        anchor = self.agent._goal[2]
        if goal_view is not self.goal:  # a new goal: where its anchor was seen, against the goal
            self.goal = goal_view
            k = next(i for i in range(len(self.es)) if np.array_equal(self.es.views[i], goal_view))
            goal = self.es.states[k]
            self.anchor_m.append(min(geo.geodesic(self._entry_state(anchor), goal), 99.0))
            self.nearest_m.append(min(min(geo.geodesic(self._entry_state(j), goal) for j in range(memory.size)), 99.0))
        node = memory.waypoint(anchor, self.agent.cfg.policy.waypoint_ahead)
        self.path_found.append(node is not None)
        shown = node is not None and node != anchor
        self.shown.append(shown)
        if shown:
            self.waypoint_m.append(min(geo.geodesic(self.base.state, self._entry_state(node)), 99.0))
        return action


def run_probe(run, eval_set, n, make_probe):
    """The evaluation protocol on the first n goals of eval_set with RUN's agent wrapped by make_probe(agent, env,
    eval set): (the probe, the protocol's result)."""
    agent = PolicyAgent.from_run(run)
    cfg = agent_cfg(run)
    env = eval_env(run_house(run), cfg)
    es = EvalSet.load(eval_set).head(int(n))
    probe = make_probe(agent, env, es)
    return probe, navigation_eval(env, probe, es, cfg.stages.nav_explore_steps, cfg.stages.nav_steps)


def main(run, eval_set, n):
    probe, res = run_probe(run, eval_set, n, Probe)
    a, w = np.array(probe.anchor_m), np.array(probe.waypoint_m)
    print(json.dumps({
        "run": run, "goals": len(a), "spl": res["spl"], "success": res["success"],
        "anchor_m_median": float(np.median(a)), "anchor_within_1m": float(np.mean(a <= 1)),
        "anchor_within_2m": float(np.mean(a <= 2)), "anchor_over_5m": float(np.mean(a > 5)),
        "nearest_entry_m_median": float(np.median(probe.nearest_m)),
        "nearest_entry_within_1m": float(np.mean(np.array(probe.nearest_m) <= 1)),
        "nearest_entry_within_2m": float(np.mean(np.array(probe.nearest_m) <= 2)),
        "steps": len(probe.shown), "steps_with_a_path": float(np.mean(probe.path_found)),
        "steps_shown_a_waypoint": float(np.mean(probe.shown)),
        "waypoint_m_median": float(np.median(w)) if len(w) else None}, indent=1))


if __name__ == "__main__":
    main(*sys.argv[1:4])
