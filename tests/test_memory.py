import numpy as np
import torch
import torch.nn as nn

from selfnav.agent.memory import MemoryGraph, SceneMemory
from selfnav.agent.nets import ReachabilityNet


class LineR(nn.Module):
    """A hand-made R on a line: features are positions; R(a, b) = sigmoid(10 (1 - |a - b|)), > 0.5 within 1 m."""

    feat_dim = 1

    def __init__(self):
        super().__init__()
        self.f_b = nn.Linear(1, 1, bias=False)

    def query_key(self, g):
        return g

    def memory_key(self, g):
        return -g

    def logits_from_keys(self, q, k):
        return (10 * (1 - (q + k).abs())).squeeze(-1)


def _mem(cap=10):
    return SceneMemory(LineR(), tau=0.5, capacity=cap, obs_shape=(2, 2, 3))


def _feed(mem, xs):
    return [mem.step(torch.tensor([float(x)]), np.zeros((2, 2, 3), np.uint8), t) for t, x in enumerate(xs)]


def test_insertion_rule_closest_and_graph():
    mem = _mem()
    out = _feed(mem, [0.0, 0.5, 1.6, 0.9, 3.0, 1.7, 0.1])
    assert [o.inserted for o in out] == [True, False, True, False, True, False, False]
    assert out[0].novelty == 0.0  # empty memory
    assert [o.closest for o in out] == [0, 0, 1, 1, 2, 1, 0]
    assert mem.size == 3 and list(mem.steps[:3]) == [0, 2, 4]
    assert mem.graph.edges() == [(0, 1), (1, 0), (1, 2), (2, 1)]
    assert mem.graph.shortest_path_length(0, 2) == 2
    assert mem.graph.shortest_path_length(2, 2) == 0


def test_directed_graph_and_unreachable():
    g = MemoryGraph()
    for _ in range(3):
        g.add_node()
    g.add_edge(0, 1)
    assert g.shortest_path_length(0, 1) == 1
    assert g.shortest_path_length(1, 0) == float("inf")  # directed
    assert g.shortest_path_length(2, 0) == float("inf")


def test_capacity_bound_and_reset():
    mem = _mem(cap=2)
    out = _feed(mem, [0.0, 2.0, 4.0])
    assert mem.size == 2 and out[2].full and not out[2].inserted
    mem.reset()
    assert mem.size == 0 and mem.graph.edges() == []
    assert _feed(mem, [7.0])[0].inserted


def test_batched_novelty_equals_pairwise_f():
    torch.manual_seed(0)
    net = ReachabilityNet(g_width=0.125, hidden=32).eval()
    mem = SceneMemory(net, tau=0.99, capacity=50, obs_shape=(32, 32, 3))
    feats = torch.randn(20, net.feat_dim)
    for t, f in enumerate(feats):
        mem.step(f, np.zeros((32, 32, 3), np.uint8), t)
    x = torch.randn(net.feat_dim)
    batched = mem.reach_probs(x)
    loop = torch.stack([torch.sigmoid(net.f(x[None], mem.feats[j][None]))[0] for j in range(mem.size)])
    assert torch.allclose(batched, loop, atol=1e-6)


def test_graph_distances_follow_every_change_of_the_graph():
    g = MemoryGraph()
    assert [g.add_node() for _ in range(4)] == [0, 1, 2, 3]
    g.add_edge(0, 1)
    g.add_edge(1, 2)
    assert g.distances_to(2).tolist() == [2, 1, 0, np.inf]
    g.add_edge(2, 3)  # the goal's distances do not change: the cached answer still holds
    assert g.distances_to(2).tolist() == [2, 1, 0, np.inf]
    assert g.distances_to(3).tolist() == [3, 2, 1, 0]
    g.add_edge(0, 3)  # a shortcut: the cache must not answer
    assert g.distances_to(3).tolist() == [1, 2, 1, 0]
    g.add_edge(1, 3)
    assert g.distances_to(3).tolist() == [1, 1, 1, 0]
    g.add_edge(1, 3)  # an edge already there changes nothing
    assert g.distances_to(3).tolist() == [1, 1, 1, 0]
    n = g.add_node()  # a new node: unreachable until an edge reaches it
    assert n == 4 and g.distances_to(3).tolist() == [1, 1, 1, 0, np.inf]
    g.reset()
    assert g.add_node() == 0 and g.distances_to(0).tolist() == [0]
    g.reset()  # the version must never come back to one the cache holds
    g.add_node()
    g.add_node()
    assert g.distances_to(1).tolist() == [np.inf, 0]
    g.add_edge(0, 1)
    g.add_node()
    assert g.distances_to(1).tolist() == [1, 0, np.inf]


def test_memory_batch_pads_with_minus_one_steps():
    from selfnav.agent.memory import memory_batch

    a, b, c = _mem(), _mem(), _mem()
    _feed(a, [0.0, 5.0])  # two entries, at steps 0 and 1
    assert a.obs.dtype == np.uint8
    mem, step = memory_batch([a, b])
    assert mem.shape == (2, 2, 1) and mem[0, :, 0].tolist() == [0.0, 5.0] and mem[1].abs().sum() == 0
    assert step.dtype == torch.long and step.tolist() == [[0, 1], [-1, -1]]
    mem, step = memory_batch([b, c])  # all empty: one padded slot each
    assert mem.shape == (2, 1, 1) and step.tolist() == [[-1], [-1]]


def test_goal_candidates_are_far_entries_nearest_first_on_the_graph():
    """Entries at 0, 1.6, 3.2, 4.8, 6.4 on a line, walked there, back and there again, form the chain
    0 - 1 - 2 - 3 - 4 both ways, the agent localised at entry 4 and standing at 6.4: R says it is at entry 4 only,
    so 0-3 are the goals; within 2 edges of entry 4, 2 and 3; within 0 edges none is far, so all the far ones again.
    An agent standing at the only entry gets that entry."""
    mem = _mem()
    _feed(mem, [0.0, 1.6, 3.2, 4.8, 6.4, 4.8, 3.2, 1.6, 0.0, 1.6, 3.2, 4.8, 6.4])
    assert mem.size == 5 and mem.prev_closest == 4
    here = torch.tensor([6.4])
    assert list(mem.goal_candidates(here, 0.5)) == [0, 1, 2, 3]
    assert list(mem.goal_candidates(here, 0.5, within=2)) == [2, 3]
    assert list(mem.goal_candidates(here, 0.5, within=0)) == [0, 1, 2, 3]
    one = _mem()
    _feed(one, [0.0])
    assert list(one.goal_candidates(torch.tensor([0.0]), 0.5)) == [0]


def test_view_goal_candidates_are_far_views_with_the_entries_they_localise_at(monkeypatch):
    """stages.nav_goals = walked: the same chain of entries at 0, 1.6, 3.2, 4.8, 6.4, the agent at 6.4 localised at
    entry 4, and views walked at 0.3, 1.5, 3.0, 5.0, 6.2, 6.5: R localises them at entries 0, 1, 2, 3, 4, 4; the last
    two are where the agent stands (within 1 m), so views 0-3 are the goals; within 2 edges of entry 4, views 2 and 3
    (their entries 2 and 3); within 0 edges none is far, so all the far ones again. Standing by every view, every
    view is a candidate; with an empty SMB no view has an entry."""
    mem = _mem()
    _feed(mem, [0.0, 1.6, 3.2, 4.8, 6.4, 4.8, 3.2, 1.6, 0.0, 1.6, 3.2, 4.8, 6.4])
    views = torch.tensor([[0.3], [1.5], [3.0], [5.0], [6.2], [6.5]])
    here = torch.tensor([6.4])
    far, nodes = mem.view_goal_candidates(here, views, 0.5)
    assert list(far) == [0, 1, 2, 3] and list(nodes) == [0, 1, 2, 3, 4, 4]
    assert list(mem.view_goal_candidates(here, views, 0.5, within=2)[0]) == [2, 3]
    assert list(mem.view_goal_candidates(here, views, 0.5, within=0)[0]) == [0, 1, 2, 3]
    assert list(mem.view_goal_candidates(torch.tensor([6.3]), views[4:], 0.5)[0]) == [0, 1]
    far, nodes = _mem().view_goal_candidates(here, views, 0.5)
    assert list(far) == [0, 1, 2, 3] and list(nodes) == [-1] * 6
    monkeypatch.setattr("selfnav.agent.memory.VIEW_BLOCK_FLOATS", 10)  # two views per pass: the same answer
    far, nodes = mem.view_goal_candidates(here, views, 0.5)
    assert list(far) == [0, 1, 2, 3] and list(nodes) == [0, 1, 2, 3, 4, 4]


def test_next_on_path_walks_the_shortest_path_towards_the_goal():
    """A chain 0 - 1 - 2 - 3 - 4 both ways plus a one-way shortcut 0 -> 3, and a node 5 with no edges: from 0 the
    goal 3 is one edge away (the shortcut), from 4 back to 0 the path is 3, 2, 1, 0 (the shortcut is one-way); from
    1, paths to 3 through 0 and through 2 tie and the lowest-numbered node is taken; ahead past the goal stops at it;
    no path, or no localisation, gives None."""
    g = MemoryGraph()
    for _ in range(6):
        g.add_node()
    for a, b in [(0, 1), (1, 2), (2, 3), (3, 4)]:
        g.add_edge(a, b)
        g.add_edge(b, a)
    g.add_edge(0, 3)
    assert g.next_on_path(0, 3) == 3
    assert g.next_on_path(0, 4) == 3 and g.next_on_path(0, 4, ahead=2) == 4
    assert g.next_on_path(4, 0) == 3 and g.next_on_path(4, 0, ahead=3) == 1
    assert g.next_on_path(4, 0, ahead=9) == 0 and g.next_on_path(3, 3) == 3
    assert g.next_on_path(1, 3) == 0 and g.next_on_path(2, 0) == 1
    assert g.next_on_path(5, 3) is None and g.next_on_path(3, 5) is None and g.next_on_path(None, 3) is None


def test_waypoint_and_localise_read_the_smb():
    """The line memory of the test above (entries 0-4 at 0, 1.6, 3.2, 4.8, 6.4, localised at 4): the waypoint one
    edge towards entry 0 is entry 3, two edges entry 2; a view at 1.5 localises at entry 1; an empty SMB at nothing."""
    mem = _mem()
    _feed(mem, [0.0, 1.6, 3.2, 4.8, 6.4, 4.8, 3.2, 1.6, 0.0, 1.6, 3.2, 4.8, 6.4])
    assert mem.prev_closest == 4
    assert mem.waypoint(0, 1) == 3 and mem.waypoint(0, 2) == 2 and mem.waypoint(4, 1) == 4
    assert mem.localise(torch.tensor([1.5])) == 1
    assert _mem().localise(torch.tensor([1.5])) is None
