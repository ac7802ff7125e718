"""What a distance-loss run's head learnt (ppo.distance_coef, session 31):
python docs/results/nav_dev_h2/distance_head.py RUN EVAL_SET N_GOALS

Runs the evaluation protocol on the first N_GOALS goals of EVAL_SET with RUN's agent and, at each navigation step,
reads the navigation policy's distance head on the inputs it acted on. Its prediction is compared with what it was
trained on, the memory-graph distance l from x_t's localisation to the goal's (here the entry R localises the goal
view at, as at evaluation), both as log(1 + min(l, 20)), and with the true geodesic distance to the goal, which the
agent never sees. Prints JSON: the share of the target's spread the head explains, and the rank correlations
(Spearman, ties at their mean rank)."""

import json
import sys

import numpy as np
import torch

from selfnav.agent.memory import memory_batch
from selfnav.evaluation.graph_fidelity import spearman  # ties at their mean rank
from selfnav.learner.ppo import distance_target
from waypoints import run_probe  # this folder's: the protocol with a probe around the run's agent


class Probe:
    def __init__(self, agent, env, es):
        self.agent, self.base, self.es = agent, env.unwrapped, es
        self.pred, self.graph, self.true = [], [], []

    def reset(self):
        self.agent.reset()
        self.goal = None

    @torch.no_grad()
    def act(self, obs, t, goal_view=None):
        action = self.agent.act(obs, t, goal_view)  # x_t observed: the memory is the one it acted with
        if goal_view is None:
            return action
        step, memory = self.agent.step, self.agent.memory
        if goal_view is not self.goal:
            self.goal = goal_view
            k = next(i for i in range(len(self.es)) if np.array_equal(self.es.views[i], goal_view))
            self.goal_state = self.es.states[k]
            self.anchor = memory.localise(step.embed([goal_view])[0])
        mem, mem_step = memory_batch(step.memories)
        _, _, pred = step.models["navigate"](torch.from_numpy(obs[None, None]), torch.tensor([[t]]), mem, mem_step,
                                             torch.from_numpy(goal_view[None, None]), with_distance=True)
        l = memory.graph.shortest_path_length(memory.prev_closest, self.anchor) if self.anchor is not None else np.inf
        self.pred.append(float(pred[0, 0]))
        self.graph.append(l)
        self.true.append(min(self.base.geometry.geodesic(self.base.state, self.goal_state), 99.0))
        return action


def main(run, eval_set, n):
    probe, res = run_probe(run, eval_set, n, Probe)
    pred, graph, true = map(np.array, (probe.pred, probe.graph, probe.true))
    known = np.isfinite(graph)
    target = distance_target(torch.from_numpy(graph[known])).numpy()
    err = target - pred[known]
    print(json.dumps({
        "run": run, "goals": int(n), "spl": res["spl"], "steps": len(pred), "steps_with_a_path": float(known.mean()),
        "graph_l_median": float(np.median(graph[known])), "explained_of_graph_target": float(1 - err.var() / target.var()),
        "spearman_pred_graph": spearman(pred[known], graph[known]),
        "spearman_pred_true_m": spearman(pred, true), "spearman_graph_true_m": spearman(graph[known], true[known]),
    }, indent=1))


if __name__ == "__main__":
    main(*sys.argv[1:])
