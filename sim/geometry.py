"""Ground-truth geometry of a house: exact collisions, the navigable grid, geodesic distance, floors and coverage.

The agent is a vertical cylinder of radius `radius`. Its configuration space is split into *layers*: one per floor
and one per flight of stairs. On a floor layer the obstacles are that floor's colliding solids (those overlapping the
body's height); a flight's footprint is enclosed on three sides there and entering it through the open end moves the
agent onto the stair layer, whose only obstacles are the two flanking walls and whose ends lead back to the two
floors. Motion is a swept circle against the exact primitives (boxes and vertical cylinders) of the spec, so the body
never overlaps a colliding solid and a blocked move stops at contact.

All distances are metres. The navigable grid has cells of `res` metres; geodesic distances are shortest paths on its
16-neighbour lattice (straight-line error under 3%), computed with scipy's Dijkstra and cached per goal.
"""

from __future__ import annotations

import math
from collections import OrderedDict
from dataclasses import dataclass

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from selfnav.sim.houses import HouseSpec, Stairs, stair_walls_2d

AGENT_RADIUS = 0.2
AGENT_HEIGHT = 1.5
CONTACT_GAP = 1e-3  # a blocked move stops this far short of contact
_NEIGHBOURS = [(1, 0), (-1, 0), (0, 1), (0, -1), (1, 1), (1, -1), (-1, 1), (-1, -1),
               (1, 2), (2, 1), (-1, 2), (-2, 1), (1, -2), (2, -1), (-1, -2), (-2, -1)]


@dataclass
class Layer:
    kind: str  # "floor" or "stair"
    index: int  # floor number, or stair number
    boxes: np.ndarray  # [M, 4] x0, y0, x1, y1
    circles: np.ndarray  # [K, 3] cx, cy, radius
    stair: Stairs | None = None


@dataclass(frozen=True)
class AgentState:
    x: float
    y: float
    layer: int


# --- pure swept-circle maths ------------------------------------------------------------------------------------


def _ray_aabb(px, py, dx, dy, lo_x, lo_y, hi_x, hi_y):
    """Entry time of the ray p + t d into each box ([M] arrays), +inf when it never enters for t >= 0."""
    with np.errstate(divide="ignore", invalid="ignore"):
        if dx != 0.0:
            tx0, tx1 = (lo_x - px) / dx, (hi_x - px) / dx
            tx_in, tx_out = np.minimum(tx0, tx1), np.maximum(tx0, tx1)
        else:
            inside = (lo_x < px) & (px < hi_x)
            tx_in = np.where(inside, -np.inf, np.inf)
            tx_out = np.where(inside, np.inf, -np.inf)
        if dy != 0.0:
            ty0, ty1 = (lo_y - py) / dy, (hi_y - py) / dy
            ty_in, ty_out = np.minimum(ty0, ty1), np.maximum(ty0, ty1)
        else:
            inside = (lo_y < py) & (py < hi_y)
            ty_in = np.where(inside, -np.inf, np.inf)
            ty_out = np.where(inside, np.inf, -np.inf)
    t_in, t_out = np.maximum(tx_in, ty_in), np.minimum(tx_out, ty_out)
    hit = (t_in <= t_out) & (t_out > 0)
    return np.where(hit, np.maximum(t_in, 0.0), np.inf)


def _ray_circle(px, py, dx, dy, cx, cy, rad):
    """Entry time of the ray into each disc, +inf when it never enters for t >= 0."""
    fx, fy = px - cx, py - cy
    a = dx * dx + dy * dy
    b = 2 * (fx * dx + fy * dy)
    c = fx * fx + fy * fy - rad * rad
    disc = b * b - 4 * a * c
    with np.errstate(invalid="ignore"):
        t = (-b - np.sqrt(disc)) / (2 * a)
    t = np.where(c <= 0, np.where(b < 0, 0.0, np.inf), t)  # starting inside (touching): blocked only moving in
    return np.where((disc >= 0) & (t >= 0), t, np.inf)


def sweep_circle(p, d, boxes: np.ndarray, circles: np.ndarray, r: float) -> float:
    """Largest t in [0, 1] such that a disc of radius r moved from p by t*d touches no obstacle (exact).

    Each box's Minkowski sum with the disc is the union of the box grown by r along x, grown by r along y, and discs
    of radius r at its four corners; each circle's is a disc of radius R + r.
    """
    px, py = float(p[0]), float(p[1])
    dx, dy = float(d[0]), float(d[1])
    if dx == 0.0 and dy == 0.0:
        return 1.0
    t = np.inf
    if len(boxes):
        x0, y0, x1, y1 = boxes[:, 0], boxes[:, 1], boxes[:, 2], boxes[:, 3]
        t = min(t, _ray_aabb(px, py, dx, dy, x0 - r, y0, x1 + r, y1).min(),
                _ray_aabb(px, py, dx, dy, x0, y0 - r, x1, y1 + r).min())
        for cx, cy in ((x0, y0), (x0, y1), (x1, y0), (x1, y1)):
            t = min(t, _ray_circle(px, py, dx, dy, cx, cy, r).min())
    if len(circles):
        t = min(t, _ray_circle(px, py, dx, dy, circles[:, 0], circles[:, 1], circles[:, 2] + r).min())
    return float(min(t, 1.0))


def clearance(points: np.ndarray, boxes: np.ndarray, circles: np.ndarray) -> np.ndarray:
    """Distance from each point [N, 2] to the nearest obstacle (0 inside one)."""
    best = np.full(len(points), np.inf)
    x, y = points[:, 0:1], points[:, 1:2]
    for chunk in range(0, len(boxes), 256):
        b = boxes[chunk:chunk + 256]
        dx = np.maximum(np.maximum(b[None, :, 0] - x, 0), x - b[None, :, 2])
        dy = np.maximum(np.maximum(b[None, :, 1] - y, 0), y - b[None, :, 3])
        best = np.minimum(best, np.sqrt(dx * dx + dy * dy).min(axis=1))
    if len(circles):
        dc = np.hypot(x - circles[None, :, 0], y - circles[None, :, 1]) - circles[None, :, 2]
        best = np.minimum(best, np.maximum(dc, 0).min(axis=1))
    return best


def infer_floor_heights(heights: np.ndarray, min_separation: float = 0.5, bin_size: float = 0.1,
                        min_share: float = 0.05) -> list[float]:
    """The paper's floor inference: most frequent heights of random navigable samples, with non-maximum
    suppression so that kept heights are at least `min_separation` apart; peaks under `min_share` are dropped."""
    if len(heights) == 0:
        return []
    bins = np.round(np.asarray(heights) / bin_size).astype(int)
    values, counts = np.unique(bins, return_counts=True)
    order = np.argsort(-counts, kind="stable")
    kept: list[float] = []
    for i in order:
        if counts[i] < min_share * len(heights):
            break
        h = values[i] * bin_size
        if all(abs(h - k) >= min_separation for k in kept):
            kept.append(round(float(h), 3))
    return sorted(kept)


# --- the house ----------------------------------------------------------------------------------------------------


class HouseGeometry:
    """Exact collision, navigable grid and geodesic distances for one HouseSpec."""

    def __init__(self, spec: HouseSpec, radius: float = AGENT_RADIUS, res: float = 0.1, cache_size: int = 64):
        self.spec = spec
        self.radius = radius
        self.res = res
        self.layers = self._build_layers()
        fx0, fy0, fx1, fy1 = spec.footprint
        self.origin = (fx0, fy0)
        self.shape = (int(math.ceil((fx1 - fx0) / res)), int(math.ceil((fy1 - fy0) / res)))  # [nx, ny]
        self._cache: OrderedDict[int, np.ndarray] = OrderedDict()
        self._cache_size = cache_size
        self._floor_heights: list[float] | None = None
        self._build_grid()

    # layers
    def _build_layers(self) -> list[Layer]:
        spec = self.spec
        layers = []
        for fl in range(spec.n_floors):
            z0, z1 = spec.floor_z(fl) + 0.02, spec.floor_z(fl) + AGENT_HEIGHT
            boxes, circles = [], []
            for s in spec.solids:
                if not s.collides or not (s.lo[2] < z1 and s.hi[2] > z0):
                    continue
                if s.shape == "box":
                    boxes.append((s.lo[0], s.lo[1], s.hi[0], s.hi[1]))
                else:
                    circles.append(((s.lo[0] + s.hi[0]) / 2, (s.lo[1] + s.hi[1]) / 2, (s.hi[0] - s.lo[0]) / 2))
            layers.append(Layer("floor", fl, np.array(boxes, float).reshape(-1, 4),
                                np.array(circles, float).reshape(-1, 3)))
        for i, st in enumerate(spec.stairs):
            layers.append(Layer("stair", i, np.array(stair_walls_2d(st), float).reshape(-1, 4), np.zeros((0, 3)),
                                stair=st))
        return layers

    def floor_layer(self, floor: int) -> int:
        return floor

    def _stairs_of_floor(self, floor: int):
        for li, layer in enumerate(self.layers):
            st = layer.stair
            if st is not None and floor in (st.floor_low, st.floor_low + 1):
                yield li, st

    def _stair_progress(self, st: Stairs, x: float, y: float) -> float:
        x0, y0, x1, y1 = st.rect
        u = (x - x0) / (x1 - x0) if st.axis == "x" else (y - y0) / (y1 - y0)
        u = u if st.direction > 0 else 1.0 - u
        return min(max(u, 0.0), 1.0)

    def height(self, state: AgentState) -> float:
        layer = self.layers[state.layer]
        if layer.kind == "floor":
            return self.spec.floor_z(layer.index)
        st = layer.stair
        return self.spec.floor_z(st.floor_low) + self.spec.storey_height * self._stair_progress(st, state.x, state.y)

    # motion
    def move(self, state: AgentState, dx: float, dy: float) -> tuple[AgentState, bool]:
        """Move the body by (dx, dy), changing layer at stairwell ends. Returns the new state and whether a solid
        stopped the move."""
        x, y, li = state.x, state.y, state.layer
        rem = 1.0
        for _ in range(6):
            layer = self.layers[li]
            ddx, ddy = dx * rem, dy * rem
            t_hit = sweep_circle((x, y), (ddx, ddy), layer.boxes, layer.circles, self.radius)
            t_portal, nxt = self._portal(li, x, y, ddx, ddy)
            if t_portal < t_hit:
                norm = math.hypot(ddx, ddy)
                push = 1e-6 / norm
                x, y = x + ddx * (t_portal + push), y + ddy * (t_portal + push)
                rem *= 1.0 - t_portal - push
                li = nxt
                continue
            if t_hit < 1.0:
                norm = math.hypot(ddx, ddy)
                t_hit = max(0.0, t_hit - CONTACT_GAP / norm)
                return AgentState(x + ddx * t_hit, y + ddy * t_hit, li), True
            return AgentState(x + ddx, y + ddy, li), False
        return AgentState(x, y, li), True

    def _portal(self, li: int, x, y, dx, dy) -> tuple[float, int]:
        """When (as a fraction of d) the centre crosses into or out of a stairwell, and the layer it lands on."""
        layer = self.layers[li]
        best, nxt = np.inf, li
        if layer.kind == "floor":
            for sli, st in self._stairs_of_floor(layer.index):
                r = st.rect
                t = float(_ray_aabb(x, y, dx, dy, np.array([r[0]]), np.array([r[1]]), np.array([r[2]]),
                                    np.array([r[3]]))[0])
                if t <= 1.0 and t < best:
                    best, nxt = t, sli
            return best, nxt
        st = layer.stair
        x0, y0, x1, y1 = st.rect
        with np.errstate(divide="ignore"):
            ts = []
            if dx:
                ts.append((((x1 if dx > 0 else x0) - x) / dx, "x", 1 if dx > 0 else -1))
            if dy:
                ts.append((((y1 if dy > 0 else y0) - y) / dy, "y", 1 if dy > 0 else -1))
        t, axis, sign = min(ts)
        if t > 1.0 or axis != st.axis:
            return np.inf, li  # the side walls keep it in; a side exit cannot happen
        floor = st.floor_low + (1 if sign == st.direction else 0)
        return max(t, 0.0), self.floor_layer(floor)

    # the navigable grid
    def cell_centres(self) -> np.ndarray:
        nx, ny = self.shape
        xs = self.origin[0] + (np.arange(nx) + 0.5) * self.res
        ys = self.origin[1] + (np.arange(ny) + 0.5) * self.res
        gx, gy = np.meshgrid(xs, ys, indexing="ij")
        return np.stack([gx.ravel(), gy.ravel()], axis=1)  # [nx*ny, 2], index = i*ny + j

    def _build_grid(self):
        pts = self.cell_centres()
        nx, ny = self.shape
        free = np.zeros((len(self.layers), nx, ny), bool)
        for li, layer in enumerate(self.layers):
            ok = clearance(pts, layer.boxes, layer.circles) > self.radius
            if layer.kind == "floor":
                for _, st in self._stairs_of_floor(layer.index):
                    r = st.rect
                    ok &= ~((pts[:, 0] >= r[0]) & (pts[:, 0] <= r[2]) & (pts[:, 1] >= r[1]) & (pts[:, 1] <= r[3]))
                rooms = [rm.rect for rm in self.spec.rooms if rm.floor == layer.index]
                inside = np.zeros(len(pts), bool)
                for r in rooms:
                    inside |= (pts[:, 0] > r[0]) & (pts[:, 0] < r[2]) & (pts[:, 1] > r[1]) & (pts[:, 1] < r[3])
                ok &= inside
            else:
                r = layer.stair.rect
                ok &= (pts[:, 0] > r[0]) & (pts[:, 0] < r[2]) & (pts[:, 1] > r[1]) & (pts[:, 1] < r[3])
            free[li] = ok.reshape(nx, ny)
        self.free = free  # [L, nx, ny]
        self._build_graph()
        start = self.nearest_node(self.spec.start.x, self.spec.start.y, self.floor_layer(self.spec.start.floor))
        if start is None:
            raise ValueError("the start pose is not on navigable space")
        self.start_node = start
        d = self.distance_field(start)
        self.reachable = np.isfinite(d).reshape(self.free.shape)  # [L, nx, ny]

    def _build_graph(self):
        L, nx, ny = self.free.shape
        n = L * nx * ny
        rows, cols, costs = [], [], []
        idx = np.arange(n).reshape(L, nx, ny)
        f = self.free
        for di, dj in _NEIGHBOURS:
            # a move is allowed when both ends and the cells it sweeps through are free
            need = [(di, dj)]
            if abs(di) + abs(dj) == 2 and di and dj:
                need += [(di, 0), (0, dj)]
            elif abs(di) + abs(dj) == 3:
                si, sj = int(np.sign(di)), int(np.sign(dj))
                need += [(si, 0), (0, sj), (si, sj)] + ([(2 * si, 0), (2 * si, sj)] if abs(di) == 2 else
                                                         [(0, 2 * sj), (si, 2 * sj)])
            i0, i1 = max(0, -di), nx - max(0, di)
            j0, j1 = max(0, -dj), ny - max(0, dj)
            ok = f[:, i0:i1, j0:j1].copy()
            for a, b in need:
                ok &= _shifted(f, a, b, i0, i1, j0, j1)
            src = idx[:, i0:i1, j0:j1][ok]
            dst = idx[:, i0 + di:i1 + di, j0 + dj:j1 + dj][ok]
            rows.append(src)
            cols.append(dst)
            costs.append(np.full(len(src), math.hypot(di, dj) * self.res))
        for li, layer in enumerate(self.layers):  # stairwell ends: 4-neighbour links between layers
            st = layer.stair
            if st is None:
                continue
            for end_floor, at_high in ((st.floor_low, False), (st.floor_low + 1, True)):
                fli = self.floor_layer(end_floor)
                s, t = self._end_links(li, fli, st, at_high)
                rows += [s, t]
                cols += [t, s]
                costs += [np.full(len(s), self.res)] * 2
        rows, cols, costs = np.concatenate(rows), np.concatenate(cols), np.concatenate(costs)
        self.graph = csr_matrix((costs, (rows, cols)), shape=(n, n))

    def _end_links(self, sli: int, fli: int, st: Stairs, at_high: bool):
        L, nx, ny = self.free.shape
        x0, y0, x1, y1 = st.rect
        low_is_min = st.direction > 0
        at_min = (not at_high) == low_is_min
        i = lambda x: int(math.floor((x - self.origin[0]) / self.res))  # noqa: E731
        j = lambda y: int(math.floor((y - self.origin[1]) / self.res))  # noqa: E731
        src, dst = [], []
        if st.axis == "x":
            inner = i(x0 + self.res / 2) if at_min else i(x1 - self.res / 2)
            outer = inner - 1 if at_min else inner + 1
            for jj in range(max(0, j(y0)), min(ny, j(y1) + 1)):
                if 0 <= outer < nx and self.free[sli, inner, jj] and self.free[fli, outer, jj]:
                    src.append((sli * nx + inner) * ny + jj)
                    dst.append((fli * nx + outer) * ny + jj)
        else:
            inner = j(y0 + self.res / 2) if at_min else j(y1 - self.res / 2)
            outer = inner - 1 if at_min else inner + 1
            for ii in range(max(0, i(x0)), min(nx, i(x1) + 1)):
                if 0 <= outer < ny and self.free[sli, ii, inner] and self.free[fli, ii, outer]:
                    src.append((sli * nx + ii) * ny + inner)
                    dst.append((fli * nx + ii) * ny + outer)
        return np.array(src, int), np.array(dst, int)

    # nodes and distances
    def node(self, layer: int, i: int, j: int) -> int:
        nx, ny = self.shape
        return (layer * nx + i) * ny + j

    def node_xy(self, node: int) -> tuple[int, float, float]:
        nx, ny = self.shape
        layer, rest = divmod(node, nx * ny)
        i, j = divmod(rest, ny)
        return layer, self.origin[0] + (i + 0.5) * self.res, self.origin[1] + (j + 0.5) * self.res

    def nearest_node(self, x: float, y: float, layer: int, search: int = 4, mask=None) -> int | None:
        """The free cell nearest (x, y) on `layer`, within `search` cells, or None."""
        nx, ny = self.shape
        grid = self.free if mask is None else mask
        ci = int(math.floor((x - self.origin[0]) / self.res))
        cj = int(math.floor((y - self.origin[1]) / self.res))
        best, best_d = None, np.inf
        for i in range(max(0, ci - search), min(nx, ci + search + 1)):
            for j in range(max(0, cj - search), min(ny, cj + search + 1)):
                if grid[layer, i, j]:
                    d = (self.origin[0] + (i + 0.5) * self.res - x) ** 2 + (self.origin[1] + (j + 0.5) * self.res - y) ** 2
                    if d < best_d:
                        best, best_d = self.node(layer, i, j), d
        return best

    def state_node(self, state: AgentState) -> int | None:
        return self.nearest_node(state.x, state.y, state.layer)

    def distance_field(self, node: int) -> np.ndarray:
        """Geodesic distance from `node` to every node (inf where unreachable); cached (LRU)."""
        if node in self._cache:
            self._cache.move_to_end(node)
            return self._cache[node]
        d = dijkstra(self.graph, directed=True, indices=node)
        self._cache[node] = d
        if len(self._cache) > self._cache_size:
            self._cache.popitem(last=False)
        return d

    def geodesic(self, a: AgentState, b: AgentState) -> float:
        """Shortest-path length (m) between two body positions; inf when either is off the grid or unreachable."""
        na, nb = self.state_node(a), self.state_node(b)
        if na is None or nb is None:
            return math.inf
        return float(self.distance_field(nb)[na])

    def all_rooms_reachable(self) -> bool:
        """Every room has reachable floor (the generator's acceptance test)."""
        nx, ny = self.shape
        for room in self.spec.rooms:
            x0, y0, x1, y1 = room.rect
            i0, i1 = int((x0 - self.origin[0]) / self.res), int(math.ceil((x1 - self.origin[0]) / self.res))
            j0, j1 = int((y0 - self.origin[1]) / self.res), int(math.ceil((y1 - self.origin[1]) / self.res))
            if not self.reachable[self.floor_layer(room.floor), i0:i1, j0:j1].any():
                return False
        return True

    # floors, rooms and coverage
    def reachable_nodes(self) -> np.ndarray:
        return np.flatnonzero(self.reachable.ravel())

    def sample_states(self, rng: np.random.Generator, n: int) -> list[AgentState]:
        nodes = rng.choice(self.reachable_nodes(), size=n)
        out = []
        for nd in nodes:
            layer, x, y = self.node_xy(int(nd))
            out.append(AgentState(x, y, layer))
        return out

    def floor_heights(self) -> list[float]:
        """Floors inferred as the paper does, from 2000 random navigable samples (seeded by the house)."""
        if self._floor_heights is None:
            rng = np.random.default_rng(self.spec.seed)
            hs = np.array([self.height(s) for s in self.sample_states(rng, 2000)])
            self._floor_heights = infer_floor_heights(hs)
        return self._floor_heights

    def floor_of(self, z: float) -> int:
        hs = self.floor_heights()
        return int(np.argmin([abs(z - h) for h in hs]))

    def room_of(self, state: AgentState) -> int:
        layer = self.layers[state.layer]
        floor = layer.index if layer.kind == "floor" else layer.stair.floor_low
        for room in self.spec.rooms:
            r = room.rect
            if room.floor == floor and r[0] <= state.x <= r[2] and r[1] <= state.y <= r[3]:
                return room.id
        return -1

    def coverage_shape(self) -> tuple[int, int, int]:
        fx0, fy0, fx1, fy1 = self.spec.footprint
        return len(self.floor_heights()), int(math.ceil(fx1 - fx0)), int(math.ceil(fy1 - fy0))

    def coverage_cell(self, state: AgentState) -> tuple[int, int, int]:
        """(inferred floor, i, j) of the 1 m x 1 m coverage cell the body is in."""
        f = self.floor_of(self.height(state))
        _, cx, cy = self.coverage_shape()
        i = min(max(int(math.floor(state.x - self.origin[0])), 0), cx - 1)
        j = min(max(int(math.floor(state.y - self.origin[1])), 0), cy - 1)
        return f, i, j

    def coverable_cells(self) -> np.ndarray:
        """[F, cx, cy] bool: coverage cells that contain reachable space (the most an agent can cover)."""
        out = np.zeros(self.coverage_shape(), bool)
        for nd in self.reachable_nodes():
            layer, x, y = self.node_xy(int(nd))
            out[self.coverage_cell(AgentState(x, y, layer))] = True
        return out


def _shifted(f, a, b, i0, i1, j0, j1):
    return f[:, i0 + a:i1 + a, j0 + b:j1 + b]


class Coverage:
    """The paper's coverage metric: 1 m x 1 m cells visited, one grid per inferred floor."""

    def __init__(self, geo: HouseGeometry):
        self.geo = geo
        self.visited = np.zeros(geo.coverage_shape(), bool)  # [F, cx, cy]

    def visit(self, state: AgentState) -> bool:
        """Mark the body's cell; True when the cell is new (the oracle exploration reward's event)."""
        cell = self.geo.coverage_cell(state)
        new = not self.visited[cell]
        self.visited[cell] = True
        return new

    @property
    def cells(self) -> int:
        return int(self.visited.sum())

    @property
    def m2(self) -> float:
        return float(self.cells)  # each cell is 1 m^2
