"""The seeded house generator: an integer seed (and size options) in, a HouseSpec out.

Layout works in integer decimetres so that rooms share walls exactly; it is converted to metres at the end.
Floor plans: a corridor strip with rooms on both sides (BSP-split), or a plain BSP for small houses; doors on a random
spanning tree of the room adjacency (plus a few extra loops); the entrance door at one end of the corridor; furniture
against walls and in room centres, kept clear of doors and stairs; a straight enclosed flight of stairs for houses
with two floors. Every house is checked for connectivity on the navigable grid before it is returned.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from selfnav.sim.geometry import HouseGeometry
from selfnav.sim.houses import WALL_T, HouseSpec, Material, Pose, Room, Solid, Stairs, stair_walls_2d

DM = 0.1  # metres per layout unit
DOOR_H = 2.1
MIN_ROOM = 24  # dm, smallest room side

ROOM_KINDS = ("living", "kitchen", "bedroom", "bathroom", "office", "bedroom", "dining", "bedroom", "storage")
FURNITURE = {  # kind -> list of (name, w, d, h, shape, placement) with w along the wall, d away from it
    "living": [("sofa", 2.0, 0.9, 0.8, "box", "wall"), ("tv_stand", 1.5, 0.45, 0.6, "box", "wall"),
               ("armchair", 0.8, 0.8, 0.8, "box", "wall"), ("coffee_table", 1.0, 0.6, 0.45, "box", "centre")],
    "kitchen": [("counter", 2.4, 0.6, 0.9, "box", "wall"), ("fridge", 0.7, 0.7, 1.8, "box", "wall"),
                ("kitchen_table", 1.2, 0.8, 0.75, "box", "centre")],
    "dining": [("dining_table", 1.6, 0.9, 0.75, "box", "centre"), ("sideboard", 1.6, 0.45, 0.9, "box", "wall")],
    "bedroom": [("bed", 1.6, 2.0, 0.55, "box", "wall"), ("wardrobe", 1.2, 0.6, 2.0, "box", "wall"),
                ("nightstand", 0.45, 0.45, 0.55, "box", "wall")],
    "bathroom": [("bathtub", 1.7, 0.75, 0.55, "box", "wall"), ("sink", 0.8, 0.5, 0.85, "box", "wall"),
                 ("toilet", 0.5, 0.5, 0.45, "cylinder", "wall")],
    "office": [("desk", 1.4, 0.7, 0.75, "box", "wall"), ("bookshelf", 1.0, 0.35, 1.9, "box", "wall"),
               ("chair", 0.5, 0.5, 0.9, "cylinder", "centre")],
    "storage": [("shelf", 1.2, 0.5, 1.9, "box", "wall"), ("crate", 0.7, 0.7, 0.7, "box", "wall")],
    "corridor": [("cabinet", 0.8, 0.35, 0.9, "box", "wall")],
    "hall": [("cabinet", 0.8, 0.35, 0.9, "box", "wall")],
}

WALL_PATTERNS = ("stripes", "damask", "plain", "brick", "tiles")
FLOOR_PATTERNS = ("wood", "tiles", "carpet", "wood", "plain")
FURNITURE_PATTERNS = ("wood", "plain", "carpet", "plain", "stripes")


class _Materials:
    """Collects materials and hands out indices."""

    def __init__(self, rng: np.random.Generator):
        self.rng = rng
        self.items: list[Material] = []

    def add(self, kind: str, base=None, scale: float | None = None, contrast: float = 0.35) -> int:
        rng = self.rng
        a = np.asarray(base if base is not None else rng.integers(40, 230, 3), float)
        b = np.clip(a * (1 - contrast) + rng.integers(0, 255, 3) * contrast * 0.5, 0, 255)
        if scale is None:
            scale = float(rng.uniform(0.5, 1.5))
        self.items.append(Material(kind=kind, color_a=tuple(int(v) for v in a), color_b=tuple(int(v) for v in b),
                                   scale=round(scale, 3), seed=int(rng.integers(0, 2**31 - 1))))
        return len(self.items) - 1


def _bsp(rng, rect, k):
    """Split rect (dm ints) into k rectangles, always splitting the largest splittable one along its long side."""
    rects = [rect]
    while len(rects) < k:
        order = sorted(range(len(rects)), key=lambda i: -(rects[i][2] - rects[i][0]) * (rects[i][3] - rects[i][1]))
        for i in order:
            x0, y0, x1, y1 = rects[i]
            w, h = x1 - x0, y1 - y0
            along_x = w >= h
            span = w if along_x else h
            if span < 2 * MIN_ROOM:
                continue
            cut = int(rng.integers(max(MIN_ROOM, int(span * 0.35)), min(span - MIN_ROOM, int(span * 0.65)) + 1))
            if along_x:
                rects[i:i + 1] = [(x0, y0, x0 + cut, y1), (x0 + cut, y0, x1, y1)]
            else:
                rects[i:i + 1] = [(x0, y0, x1, y0 + cut), (x0, y0 + cut, x1, y1)]
            break
        else:
            break  # nothing left to split
    return rects


def _shared_edge(a, b):
    """The wall segment two rooms share, as (axis, coord, lo, hi) in dm, or None. axis 'x': a wall at x=coord."""
    if a[2] == b[0] or b[2] == a[0]:
        coord = a[2] if a[2] == b[0] else a[0]
        lo, hi = max(a[1], b[1]), min(a[3], b[3])
        if hi - lo > 0:
            return ("x", coord, lo, hi)
    if a[3] == b[1] or b[3] == a[1]:
        coord = a[3] if a[3] == b[1] else a[1]
        lo, hi = max(a[0], b[0]), min(a[2], b[2])
        if hi - lo > 0:
            return ("y", coord, lo, hi)
    return None


def _layout(rng, n_rooms, width, depth):
    """Room rectangles (dm) and the index of the corridor (or None)."""
    if n_rooms < 4:
        return _bsp(rng, (0, 0, width, depth), n_rooms), None
    cw = int(rng.integers(12, 17))
    cy = int(rng.integers(int(depth * 0.4), int(depth * 0.6) + 1)) - cw // 2
    corridor = (0, cy, width, cy + cw)
    k_low = (n_rooms - 1) // 2 + int(rng.integers(0, 2)) * ((n_rooms - 1) % 2)
    low = _bsp(rng, (0, 0, width, cy), k_low)
    high = _bsp(rng, (0, cy + cw, width, depth), n_rooms - 1 - k_low)
    return [corridor] + low + high, 0


def _doors(rng, rects, corridor, forbidden, extra_p=0.25):
    """Doors as (room_a, room_b, axis, coord, lo, hi) in dm, on a random spanning tree of the adjacency."""
    cands = []
    for i in range(len(rects)):
        for j in range(i + 1, len(rects)):
            e = _shared_edge(rects[i], rects[j])
            if e is None or e[3] - e[2] < 16:
                continue
            w = rng.random() * (0.3 if corridor in (i, j) else 1.0)
            cands.append((w, i, j, e))
    cands.sort(key=lambda c: c[0])
    parent = list(range(len(rects)))

    def find(a):
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a

    doors = []
    for w, i, j, (axis, coord, lo, hi) in cands:
        tree = find(i) != find(j)
        if not tree and rng.random() > extra_p:
            continue
        dw = int(rng.integers(9, 13))
        ok = []
        for start in range(lo + 3, hi - 3 - dw + 1):
            if not any(f[0] == axis and f[1] == coord and start < f[3] and start + dw > f[2] for f in forbidden):
                ok.append(start)
        if not ok:
            continue
        s = int(rng.choice(ok))
        doors.append((i, j, axis, coord, s, s + dw))
        parent[find(i)] = find(j)
    return doors


def _intervals_minus(lo, hi, gaps):
    out, cur = [], lo
    for g0, g1 in sorted(gaps):
        if g0 > cur:
            out.append((cur, g0))
        cur = max(cur, g1)
    if cur < hi:
        out.append((cur, hi))
    return out


def _walls(rect, doors_here, z0, wall_h, material, extra_gaps=()):
    """Wall panels lining the inside of one room, with door gaps and lintels. rect and doors in dm."""
    x0, y0, x1, y1 = rect
    solids = []
    sides = [("x", x0, +1), ("x", x1, -1), ("y", y0, +1), ("y", y1, -1)]
    for axis, coord, inward in sides:
        gaps = [(d[4], d[5]) for d in doors_here if d[2] == axis and d[3] == coord]
        gaps += [(g[2], g[3]) for g in extra_gaps if g[0] == axis and g[1] == coord]
        lo, hi = (y0, y1) if axis == "x" else (x0, x1)
        c = coord * DM
        t0, t1 = (c, c + WALL_T) if inward > 0 else (c - WALL_T, c)
        along = "y" if axis == "x" else "x"
        faces = (("+" if inward > 0 else "-") + axis, "+" + along, "-" + along)
        for a, b in _intervals_minus(lo, hi, gaps):
            if axis == "x":
                solids.append(Solid("box", (t0, a * DM, z0), (t1, b * DM, z0 + wall_h), material, True, "wall",
                                    faces))
            else:
                solids.append(Solid("box", (a * DM, t0, z0), (b * DM, t1, z0 + wall_h), material, True, "wall",
                                    faces))
        for a, b in gaps:
            lo3 = (t0, a * DM, z0 + DOOR_H) if axis == "x" else (a * DM, t0, z0 + DOOR_H)
            hi3 = (t1, b * DM, z0 + wall_h) if axis == "x" else (b * DM, t1, z0 + wall_h)
            solids.append(Solid("box", lo3, hi3, material, False, "lintel"))
    return solids


def _pocket(r, inner, flush=0.05, passage=0.7):
    """Whether furniture r leaves a gap to a wall too narrow to walk (so no thin dead-end slots)."""
    gaps = (r[0] - inner[0], r[1] - inner[1], inner[2] - r[2], inner[3] - r[3])
    return any(flush < g < passage for g in gaps)


def _boxes_overlap(a, b, margin=0.0):
    return a[0] < b[2] + margin and b[0] < a[2] + margin and a[1] < b[3] + margin and b[1] < a[3] + margin


def _furnish(rng, mats, room_rect_m, kind, z0, keepout, pattern_mats, paintings):
    """Furniture and landmarks for one room. Returns solids. keepout: rects (m) nothing may cover."""
    x0, y0, x1, y1 = room_rect_m
    placed: list[tuple] = []
    solids: list[Solid] = []
    inner = (x0 + WALL_T, y0 + WALL_T, x1 - WALL_T, y1 - WALL_T)
    items = list(FURNITURE.get(kind, []))
    if kind not in ("corridor", "hall", "bathroom") and rng.random() < 0.7:
        items.append(("plant", 0.5, 0.5, 0.45, "plant", "wall"))
    if kind in ("living", "bedroom", "office") and rng.random() < 0.5:
        items.append(("lamp", 0.35, 0.35, 1.6, "lamp", "wall"))
    for name, w, d, h, shape, where in items:
        mat = int(rng.choice(pattern_mats))
        for _ in range(30):
            if where == "centre":
                if x1 - x0 < 3.0 or y1 - y0 < 3.0:
                    break
                cx, cy = rng.uniform(x0 + 1.4, x1 - 1.4), rng.uniform(y0 + 1.4, y1 - 1.4)
                along_x = rng.random() < 0.5
                hw, hd = (w / 2, d / 2) if along_x else (d / 2, w / 2)
                r = (cx - hw, cy - hd, cx + hw, cy + hd)
                gap = 0.7
            else:
                side = int(rng.integers(0, 4))
                if side < 2:  # against a wall at x = const, w runs along y
                    if y1 - y0 < w + 0.3:
                        continue
                    c = rng.uniform(inner[1] + w / 2, inner[3] - w / 2)
                    r = (inner[0], c - w / 2, inner[0] + d, c + w / 2) if side == 0 else \
                        (inner[2] - d, c - w / 2, inner[2], c + w / 2)
                else:
                    if x1 - x0 < w + 0.3:
                        continue
                    c = rng.uniform(inner[0] + w / 2, inner[2] - w / 2)
                    r = (c - w / 2, inner[1], c + w / 2, inner[1] + d) if side == 2 else \
                        (c - w / 2, inner[3] - d, c + w / 2, inner[3])
                r = (r[0] + 0.01, r[1] + 0.01, r[2] - 0.01, r[3] - 0.01)
                gap = 0.7
            if any(_boxes_overlap(r, k) for k in keepout) or any(_boxes_overlap(r, p, gap) for p in placed):
                continue
            if _pocket(r, inner):
                continue
            placed.append(r)
            solids.extend(_furniture_solids(rng, mats, name, shape, r, h, z0, mat))
            break
    # paintings: thin, non-colliding boxes on walls, landmarks for the eye only
    for _ in range(int(rng.integers(0, 3))):
        pw, ph = rng.uniform(0.5, 1.1), rng.uniform(0.4, 0.8)
        zc = z0 + rng.uniform(1.3, 1.7)
        side = int(rng.integers(0, 4))
        if (y1 - y0 if side < 2 else x1 - x0) < 1.2:  # a wall too short for a painting (a seed that used to fail)
            continue
        if side < 2:
            c = rng.uniform(y0 + 0.6, y1 - 0.6)
            xw = inner[0] if side == 0 else inner[2] - 0.02
            lo, hi = (xw, c - pw / 2, zc - ph / 2), (xw + 0.02, c + pw / 2, zc + ph / 2)
        else:
            c = rng.uniform(x0 + 0.6, x1 - 0.6)
            yw = inner[1] if side == 2 else inner[3] - 0.02
            lo, hi = (c - pw / 2, yw, zc - ph / 2), (c + pw / 2, yw + 0.02, zc + ph / 2)
        fp = (min(lo[0], hi[0]), min(lo[1], hi[1]), max(lo[0], hi[0]), max(lo[1], hi[1]))
        if any(_boxes_overlap(fp, k, 0.1) for k in keepout) or any(_boxes_overlap(fp, p, 0.05) for p in placed):
            continue
        solids.append(Solid("box", lo, hi, int(rng.choice(paintings)), False, "painting"))
    return solids


def _furniture_solids(rng, mats, name, shape, r, h, z0, mat):
    x0, y0, x1, y1 = r
    if shape == "plant":
        pot = mats.add("plain", base=rng.integers(90, 200, 3), scale=0.3)
        leaves = mats.add("damask", base=(int(rng.integers(30, 80)), int(rng.integers(110, 180)), 50), scale=0.3)
        cx, cy, rad = (x0 + x1) / 2, (y0 + y1) / 2, (x1 - x0) / 2
        return [Solid("cylinder", (x0, y0, z0), (x1, y1, z0 + h), pot, True, "landmark"),
                Solid("sphere", (cx - rad * 1.3, cy - rad * 1.3, z0 + h), (cx + rad * 1.3, cy + rad * 1.3,
                                                                          z0 + h + rad * 2.6), leaves, False,
                      "landmark")]
    if shape == "lamp":
        cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
        shade = mats.add("plain", base=rng.integers(150, 255, 3), scale=0.3)
        return [Solid("cylinder", (cx - 0.04, cy - 0.04, z0), (cx + 0.04, cy + 0.04, z0 + h), mat, True, "landmark"),
                Solid("cylinder", (x0, y0, z0 + h), (x1, y1, z0 + h + 0.3), shade, True, "landmark")]
    if name == "bed":
        pillow = mats.add("plain", base=(235, 235, 230), scale=0.5)
        return [Solid("box", (x0, y0, z0), (x1, y1, z0 + h), mat, True, "furniture"),
                Solid("box", (x0 + 0.1, y0 + 0.1, z0 + h), (x1 - 0.1, y1 - 0.1, z0 + h + 0.08), pillow, False,
                      "furniture")]
    return [Solid(shape, (x0, y0, z0), (x1, y1, z0 + h), mat, True, "furniture")]


def _place_stairs(rng, rects, storey, wall_h, doors_forbidden):
    """Pick a room and a wall for a straight flight. Returns (room index, Stairs-like tuple in metres) or None."""
    length, width, landing = 36, 11, 12  # dm
    options = []
    for i, (x0, y0, x1, y1) in enumerate(rects):
        w, h = x1 - x0, y1 - y0
        if w >= length + 2 * landing and h >= width + 15:
            s = x0 + landing + int(rng.integers(0, w - length - 2 * landing + 1))
            options.append((i, "x", (s, y0, s + length, y0 + width)))
            options.append((i, "x", (s, y1 - width, s + length, y1)))
        if h >= length + 2 * landing and w >= width + 15:
            s = y0 + landing + int(rng.integers(0, h - length - 2 * landing + 1))
            options.append((i, "y", (x0, s, x0 + width, s + length)))
            options.append((i, "y", (x1 - width, s, x1, s + length)))
    if not options:
        return None
    return options[int(rng.integers(0, len(options)))]


def generate_house(seed: int, n_rooms: int | None = None, n_floors: int = 1, wall_height: float = 2.5,
                   storey_height: float = 2.8, max_tries: int = 20) -> HouseSpec:
    """A house from a seed. n_rooms is per floor (default: drawn from 5..8); n_floors is 1 or 2."""
    if n_floors not in (1, 2):
        raise ValueError(f"n_floors must be 1 or 2, got {n_floors}")
    if n_rooms is not None and not 1 <= n_rooms <= 16:
        raise ValueError(f"n_rooms must be in 1..16, got {n_rooms}")
    for attempt in range(max_tries):  # the generator checks its own output on the navigable grid
        rng = np.random.default_rng([seed, attempt])
        spec = _try_generate(rng, seed, n_rooms, n_floors, wall_height, storey_height)
        if spec is None:
            continue
        geo = HouseGeometry(spec)
        if geo.all_rooms_reachable():
            return replace(spec, meta={**spec.meta, "attempt": attempt})
    raise RuntimeError(f"could not generate a connected house for seed {seed} in {max_tries} tries")


def _try_generate(rng, seed, n_rooms, n_floors, wall_h, storey):
    k = int(n_rooms if n_rooms is not None else rng.integers(5, 9))
    mats = _Materials(rng)
    wall_mats = [mats.add(str(rng.choice(WALL_PATTERNS))) for _ in range(max(3, k // 2 + 1))]
    floor_mats = [mats.add(str(rng.choice(FLOOR_PATTERNS))) for _ in range(max(3, k // 2))]
    ceiling = mats.add("plain", base=(228, 226, 220), scale=2.0, contrast=0.05)
    furn_mats = [mats.add(str(rng.choice(FURNITURE_PATTERNS)), scale=0.6) for _ in range(6)]
    paintings = [mats.add("painting", scale=1.0, contrast=0.9) for _ in range(4)]
    door_mat = mats.add("wood", base=(120, 70, 40), scale=0.8)
    stair_mat = mats.add("wood", base=(150, 110, 70), scale=0.5)

    area = k * rng.uniform(14, 22) * 100  # dm^2
    aspect = rng.uniform(1.15, 1.7)
    width = int(round(math.sqrt(area * aspect)))
    depth = int(round(area / width))
    if n_floors == 2:
        width = max(width, 36 + 2 * 12 + 10)
    rects, corridor = _layout(rng, k, width, depth)
    if len(rects) < k:
        return None

    stair = None
    forbidden = []
    if n_floors == 2:
        stair = _place_stairs(rng, rects, storey, wall_h, forbidden)
        if stair is None:
            return None
        si, axis, srect = stair
        # no door may open onto the stairwell's long walls
        if axis == "x":
            forbidden = [("y", srect[1], srect[0] - 2, srect[2] + 2), ("y", srect[3], srect[0] - 2, srect[2] + 2)]
        else:
            forbidden = [("x", srect[0], srect[1] - 2, srect[3] + 2), ("x", srect[2], srect[1] - 2, srect[3] + 2)]

    rooms, solids, stairs = [], [], []
    west = [i for i, r in enumerate(rects) if r[0] == 0]  # the entrance door is in the west exterior wall
    entrance_room = corridor if corridor is not None else max(west, key=lambda i: rects[i][3] - rects[i][1])
    er = rects[entrance_room]
    entrance_gap = ("x", er[0], (er[1] + er[3]) // 2 - 5, (er[1] + er[3]) // 2 + 5)
    for fl in range(n_floors):
        z0 = fl * storey
        doors = _doors(rng, rects, corridor, forbidden)
        kinds = list(rng.permutation(ROOM_KINDS))
        base_id = len(rooms)
        for i, r in enumerate(rects):
            kind = "corridor" if i == corridor else ("hall" if stair and i == stair[0] else kinds[i % len(kinds)])
            rooms.append(Room(id=base_id + i, floor=fl, kind=str(kind), rect=tuple(v * DM for v in r),
                              floor_material=int(rng.choice(floor_mats)), wall_material=int(rng.choice(wall_mats)),
                              ceiling_material=ceiling))
        for i, r in enumerate(rects):
            here = [d for d in doors if i in (d[0], d[1])]
            solids.extend(_walls(r, here, z0, wall_h, rooms[base_id + i].wall_material))
        keepouts = {i: [] for i in range(len(rects))}
        for d in doors:  # keep 1 m in front of every door clear, on both sides
            a, c, lo, hi = d[2], d[3] * DM, d[4] * DM, d[5] * DM
            box = (c - 1.0, lo - 0.3, c + 1.0, hi + 0.3) if a == "x" else (lo - 0.3, c - 1.0, hi + 0.3, c + 1.0)
            keepouts[d[0]].append(box)
            keepouts[d[1]].append(box)
        if fl == 0:
            c = entrance_gap[1] * DM
            y_lo, y_hi = entrance_gap[2] * DM, entrance_gap[3] * DM
            solids.append(Solid("box", (c + WALL_T, y_lo, z0), (c + WALL_T + 0.03, y_hi, z0 + DOOR_H), door_mat,
                                True, "door"))
            keepouts[entrance_room].append((c, y_lo - 0.5, c + 1.6, y_hi + 0.5))
        if stair is not None:
            si, axis, srect = stair
            sm = tuple(v * DM for v in srect)
            land = 1.3
            keep = (sm[0] - land, sm[1], sm[2] + land, sm[3]) if axis == "x" else (sm[0], sm[1] - land, sm[2],
                                                                                   sm[3] + land)
            keepouts[si].append((keep[0] - 0.7, keep[1] - 0.7, keep[2] + 0.7, keep[3] + 0.7))
        for i, r in enumerate(rects):
            room = rooms[base_id + i]
            solids.extend(_furnish(rng, mats, room.rect, room.kind, z0, keepouts[i], furn_mats, paintings))

    if stair is not None:
        si, axis, srect = stair
        direction = int(rng.choice([1, -1]))
        st = Stairs(rect=tuple(v * DM for v in srect), axis=axis, direction=direction, floor_low=0,
                    material=stair_mat)
        stairs.append(st)
        solids.extend(stair_solids(st, storey, wall_h, wall_mat=rooms[si].wall_material, rail_mat=door_mat))

    start_x = entrance_gap[1] * DM + 0.8
    start_y = (entrance_gap[2] + entrance_gap[3]) / 2 * DM
    return HouseSpec(seed=seed, n_floors=n_floors, wall_height=wall_h, storey_height=storey,
                     footprint=(0.0, 0.0, width * DM, depth * DM), materials=tuple(mats.items), rooms=tuple(rooms),
                     solids=tuple(solids), stairs=tuple(stairs), start=Pose(start_x, start_y, 0, 0.0),
                     meta={"generator": "selfnav.housegen/1", "n_rooms_per_floor": k})


def stair_solids(st: Stairs, storey: float, wall_h: float, wall_mat: int, rail_mat: int, n_steps: int = 14):
    """Steps, the enclosing walls on the lower floor, the railings round the stairwell on the upper floor."""
    x0, y0, x1, y1 = st.rect
    zl, zh = st.floor_low * storey, (st.floor_low + 1) * storey
    out = []
    along_lo, along_hi = (x0, x1) if st.axis == "x" else (y0, y1)
    run = (along_hi - along_lo) / n_steps
    for i in range(n_steps):
        # step i (counted from the low end) spans from its nose to the high end
        if st.direction > 0:
            a, b = along_lo + i * run, along_hi
        else:
            a, b = along_lo, along_hi - i * run
        top = zl + (i + 1) * storey / n_steps
        if st.axis == "x":
            out.append(Solid("box", (a, y0 + WALL_T, zl), (b, y1 - WALL_T, top), st.material, False, "step"))
        else:
            out.append(Solid("box", (x0 + WALL_T, a, zl), (x1 - WALL_T, b, top), st.material, False, "step"))
    sides = stair_walls_2d(st)
    for lo2 in sides:  # full-height on both floors (a room wall may already stand there: harmless overlap)
        out.append(Solid("box", (lo2[0], lo2[1], zl), (lo2[2], lo2[3], zl + wall_h), wall_mat, True, "wall"))
        out.append(Solid("box", (lo2[0], lo2[1], zh), (lo2[2], lo2[3], zh + 1.0), rail_mat, True, "railing"))
    # lower floor: wall across the high end (the space under the flight); upper floor: railing across the low end
    hi_end, lo_end = _end_strips(st)
    out.append(Solid("box", (hi_end[0], hi_end[1], zl), (hi_end[2], hi_end[3], zl + wall_h), wall_mat, True, "wall"))
    out.append(Solid("box", (lo_end[0], lo_end[1], zh), (lo_end[2], lo_end[3], zh + 1.0), rail_mat, True, "railing"))
    return out


def _end_strips(st: Stairs):
    """Thin strips (x0, y0, x1, y1) across the high end and the low end of a flight, inside its footprint."""
    x0, y0, x1, y1 = st.rect
    if st.axis == "x":
        a, b = (x1 - WALL_T, y0, x1, y1), (x0, y0, x0 + WALL_T, y1)
    else:
        a, b = (x0, y1 - WALL_T, x1, y1), (x0, y0, x1, y0 + WALL_T)
    return (a, b) if st.direction > 0 else (b, a)
