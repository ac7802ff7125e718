import heapq
import math

import numpy as np
import pybullet as p
import pytest

from selfnav.sim.geometry import (_NEIGHBOURS, AgentState, Coverage, HouseGeometry, clearance, infer_floor_heights,
                                  sweep_circle)
from selfnav.sim.housegen import generate_house
from selfnav.sim.world import collision_client
from tests.conftest import hand_plan


def test_sweep_circle_hand_cases():
    box = np.array([[2.0, -1.0, 3.0, 1.0]])
    none = np.zeros((0, 3))
    # head-on: the centre stops r = 0.5 before the face at x = 2, i.e. after 1.5 of a 4 m move
    assert sweep_circle((0, 0), (4, 0), box, none, 0.5) == pytest.approx(1.5 / 4)
    # passing beside the box with 0.1 m to spare: no contact
    assert sweep_circle((0, 1.6), (4, 0), box, none, 0.5) == 1.0
    # grazing the rounded corner: centre at y = 1.3 meets the corner disc at x = 2 - sqrt(0.25 - 0.09) = 1.6
    assert sweep_circle((0, 1.3), (4, 0), box, none, 0.5) == pytest.approx(1.6 / 4)
    circ = np.array([[5.0, 0.0, 1.0]])
    assert sweep_circle((0, 0), (10, 0), np.zeros((0, 4)), circ, 0.5) == pytest.approx(3.5 / 10)
    # moving away from a touching obstacle is free
    assert sweep_circle((1.5, 0), (-1, 0), box, none, 0.5) == 1.0


def test_blocked_forward_stops_at_contact(plan):
    geo = HouseGeometry(plan)
    s, hit = geo.move(AgentState(2.0, 2.5, 0), 2.0, 0.0)  # into the partition above the door
    assert hit and s.x == pytest.approx(3 - 0.05 - 0.2 - 1e-3, abs=1e-6)
    s, hit = geo.move(AgentState(2.0, 1.5, 0), 2.0, 0.0)  # through the door
    assert not hit and s.x == pytest.approx(4.0)


def _brute_force(free, res, src):
    """Textbook Dijkstra over the 16-neighbour lattice, one cell at a time (slow reference)."""
    nx, ny = free.shape
    dist = {src: 0.0}
    heap = [(0.0, src)]
    while heap:
        d, (i, j) = heapq.heappop(heap)
        if d > dist[(i, j)]:
            continue
        for di, dj in _NEIGHBOURS:
            ok = True
            for a in range(0, abs(di) + 1):  # every cell in the move's bounding box must be free
                for b in range(0, abs(dj) + 1):
                    ii, jj = i + int(math.copysign(a, di)), j + int(math.copysign(b, dj))
                    if not (0 <= ii < nx and 0 <= jj < ny and free[ii, jj]):
                        ok = False
            if ok:
                nd = d + math.hypot(di, dj) * res
                key = (i + di, j + dj)
                if nd < dist.get(key, math.inf) - 1e-12:
                    dist[key] = nd
                    heapq.heappush(heap, (nd, key))
    return dist


def test_geodesic_equals_brute_force_and_bounds(plan):
    geo = HouseGeometry(plan, res=0.1)
    a, b = AgentState(1.0, 2.6, 0), AgentState(5.0, 2.6, 0)
    na, nb = geo.state_node(a), geo.state_node(b)
    _, ia, ja = na // (geo.shape[0] * geo.shape[1]), *divmod(na % (geo.shape[0] * geo.shape[1]), geo.shape[1])
    _, ib, jb = nb // (geo.shape[0] * geo.shape[1]), *divmod(nb % (geo.shape[0] * geo.shape[1]), geo.shape[1])
    ref = _brute_force(geo.free[0], geo.res, (ia, ja))
    assert geo.geodesic(a, b) == pytest.approx(ref[(ib, jb)], abs=1e-9)
    # analytic: around the door's top corner, grown by the body radius
    corner = np.array([3.0, 2.0 - 0.2])
    analytic = np.linalg.norm(corner - [1.0, 2.6]) + np.linalg.norm([5.0, 2.6] - corner)
    assert analytic <= geo.geodesic(a, b) <= analytic * 1.04
    # with no wall the geodesic is the straight line (16-neighbour error under 3%)
    open_geo = HouseGeometry(hand_plan(with_wall=False))
    d = open_geo.geodesic(AgentState(0.6, 0.6, 0), AgentState(5.1, 2.3, 0))
    assert math.hypot(4.5, 1.7) <= d + 1e-9 <= math.hypot(4.5, 1.7) * 1.03


def test_closed_wall_is_unreachable():
    geo = HouseGeometry(hand_plan(door=(1.0, 1.0 + 1e-3)))  # a door narrower than the body
    assert math.isinf(geo.geodesic(AgentState(1.0, 1.5, 0), AgentState(5.0, 1.5, 0)))


def test_coverage_of_scripted_path():
    geo = HouseGeometry(hand_plan(with_wall=False))
    cov = Coverage(geo)
    s = AgentState(0.5, 1.5, 0)
    cov.visit(s)
    for _ in range(4):
        s, _ = geo.move(s, 1.0, 0.0)
        cov.visit(s)
    s, _ = geo.move(s, 0.0, 1.0)  # up into the next row of cells
    assert cov.visit(s) is True and cov.visit(s) is False
    assert cov.cells == 6 and cov.m2 == 6.0


def test_floor_inference_nms():
    rng = np.random.default_rng(0)
    hs = np.concatenate([np.zeros(500), np.full(400, 2.8), rng.uniform(0, 2.8, 40), np.full(300, 0.1)])
    assert infer_floor_heights(hs) == [0.0, 2.8]


def _on_navigable(geo, s):
    layer = geo.layers[s.layer]
    c = clearance(np.array([[s.x, s.y]]), layer.boxes, layer.circles)[0]
    return c >= geo.radius - 1e-6 and geo.nearest_node(s.x, s.y, s.layer, search=4, mask=geo.reachable) is not None


@pytest.mark.parametrize("seed,floors", [(11, 1), (12, 1), (13, 2)])
def test_random_walk_stays_navigable_and_pybullet_agrees(seed, floors):
    import selfnav.sim.env as E

    env = E.HouseEnv(seed, width=32, height=24, n_floors=floors)
    geo = env.geometry
    cid = collision_client(env.spec_house)
    probe = p.createCollisionShape(p.GEOM_CYLINDER, radius=geo.radius - 2e-3, height=1.4, physicsClientId=cid)
    agent = p.createMultiBody(0, probe, -1, basePosition=[0, 0, -10], physicsClientId=cid)
    env.reset()
    rng = np.random.default_rng(seed)
    collisions, layers = 0, set()
    for _ in range(3400):
        _, _, _, _, info = env.step(int(rng.choice(3, p=[0.6, 0.2, 0.2])))
        collisions += info["collided"]
        layers.add(env.state.layer)
        assert _on_navigable(geo, env.state), env.state
        x, y, z, _ = env.pose
        p.resetBasePositionAndOrientation(agent, [x, y, z + 0.05 + 0.7], [0, 0, 0, 1], physicsClientId=cid)
        p.performCollisionDetection(physicsClientId=cid)
        lo, hi = p.getAABB(agent, physicsClientId=cid)
        for body, _ in p.getOverlappingObjects(lo, hi, physicsClientId=cid) or []:
            if body != agent:
                pts = p.getClosestPoints(agent, body, 0.0, physicsClientId=cid)
                assert not [q for q in pts if q[8] < -1e-4], (env.pose, body)
    assert collisions > 0  # the walk did push against walls
    env.close()
    p.disconnect(cid)


def test_stairs_traversal_two_floors():
    """Descend the geodesic field towards a point upstairs with forward moves only: the body climbs the flight."""
    geo = HouseGeometry(generate_house(21, n_floors=2))
    up = [n for n in geo.reachable_nodes() if geo.node_xy(int(n))[0] == 1]
    goal = int(up[len(up) // 2])
    field = geo.distance_field(goal)
    s = AgentState(geo.spec.start.x, geo.spec.start.y, 0)
    seen_layers, heights = set(), []
    for _ in range(600):
        best = None
        for yaw in np.linspace(-math.pi, math.pi, 16, endpoint=False):
            s2, _ = geo.move(s, 0.25 * math.cos(yaw), 0.25 * math.sin(yaw))
            n2 = geo.state_node(s2)
            if n2 is not None and (best is None or field[n2] < best[0]):
                best = (field[n2], s2)
        s = best[1]
        seen_layers.add(s.layer)
        heights.append(geo.height(s))
        if best[0] < 0.3:
            break
    assert best[0] < 0.3 and s.layer == 1
    assert 2 in seen_layers  # went through the stair layer
    assert geo.height(s) == pytest.approx(geo.spec.storey_height)
    assert max(np.diff(heights)) < 0.5  # climbed gradually
    assert geo.floor_heights() == [0.0, pytest.approx(2.8)]
