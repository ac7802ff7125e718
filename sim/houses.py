"""HouseSpec: a house as plain data.

A spec is everything needed to build a house: its rooms, every solid primitive (walls, lintels, furniture, steps,
landmarks), its stairs, its materials and its entrance pose. The builder (`actors.world`) and the ground-truth
geometry (`actors.geometry`) both read only this, so the same spec always gives the same world.

JSON round-trips exactly (`to_json` / `from_json`); `from_json` validates every field and reports all problems at
once, each naming its field path (`rooms[3].rect: x1 must exceed x0`).
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field

SPEC_VERSION = 1
SHAPES = ("box", "cylinder", "sphere")
MATERIAL_KINDS = ("plain", "stripes", "damask", "tiles", "wood", "carpet", "brick", "painting")
AXES = ("x", "y")
FACES = ("+x", "-x", "+y", "-y", "+z", "-z")


class SpecError(ValueError):
    """A HouseSpec failed validation; `problems` lists every bad field."""

    def __init__(self, problems: list[str]):
        self.problems = problems
        super().__init__("invalid HouseSpec:\n  " + "\n  ".join(problems))


@dataclass(frozen=True)
class Material:
    kind: str
    """One of MATERIAL_KINDS: the procedural pattern."""
    color_a: tuple[int, int, int]
    color_b: tuple[int, int, int]
    scale: float
    """Metres covered by one repeat of the texture."""
    seed: int
    """Seed of the pattern's own noise."""


@dataclass(frozen=True)
class Room:
    id: int
    floor: int
    kind: str
    """bedroom, kitchen, living, bathroom, office, corridor, hall ..."""
    rect: tuple[float, float, float, float]
    """x0, y0, x1, y1 in metres."""
    floor_material: int
    wall_material: int
    ceiling_material: int


@dataclass(frozen=True)
class Solid:
    shape: str
    """box: axis-aligned box from `lo` to `hi`; cylinder: vertical, centre and radius from the x-y extent of lo..hi;
    sphere: centred in lo..hi with radius half the x extent."""
    lo: tuple[float, float, float]
    hi: tuple[float, float, float]
    material: int
    collides: bool
    """Whether the agent's body collides with it (lintels and paintings do not)."""
    kind: str = "furniture"
    """wall, lintel, furniture, landmark, painting, step, railing: for humans and maps only."""
    faces: tuple[str, ...] = ()
    """Box faces to draw, from FACES ('+x' is the face at hi.x); empty draws every face but the bottom. A wall
    panel draws only its room side and its ends: the others are never seen."""


@dataclass(frozen=True)
class Stairs:
    rect: tuple[float, float, float, float]
    """The stairwell footprint x0, y0, x1, y1."""
    axis: str
    """'x' or 'y': the direction the flight climbs along."""
    direction: int
    """+1 climbs towards larger coordinates along `axis`, -1 towards smaller."""
    floor_low: int
    """The flight joins floor_low (at its low end) and floor_low + 1 (at its high end)."""
    material: int


@dataclass(frozen=True)
class Pose:
    x: float
    y: float
    floor: int
    yaw: float
    """Radians, 0 along +x, counter-clockwise."""


@dataclass(frozen=True)
class HouseSpec:
    seed: int
    n_floors: int
    wall_height: float
    storey_height: float
    """Vertical distance between consecutive floors' walking surfaces (wall height plus the slab)."""
    footprint: tuple[float, float, float, float]
    materials: tuple[Material, ...]
    rooms: tuple[Room, ...]
    solids: tuple[Solid, ...]
    stairs: tuple[Stairs, ...]
    start: Pose
    version: int = SPEC_VERSION
    meta: dict = field(default_factory=dict)

    def floor_z(self, floor: int) -> float:
        return floor * self.storey_height

    def to_json(self, indent: int | None = None) -> str:
        return json.dumps(asdict(self), indent=indent, sort_keys=True)

    @staticmethod
    def from_json(text: str) -> "HouseSpec":
        try:
            data = json.loads(text)
        except json.JSONDecodeError as e:
            raise SpecError([f"not JSON: {e}"]) from None
        return spec_from_dict(data)

    def save(self, path) -> None:
        with open(path, "w") as f:
            f.write(self.to_json(indent=1))

    @staticmethod
    def load(path) -> "HouseSpec":
        with open(path) as f:
            return HouseSpec.from_json(f.read())


# --- validation -------------------------------------------------------------------------------------------------


class _Checker:
    def __init__(self):
        self.problems: list[str] = []

    def fail(self, path: str, msg: str):
        self.problems.append(f"{path}: {msg}")

    def num(self, d: dict, key: str, path: str, lo: float | None = None, integer: bool = False):
        v = d.get(key)
        p = f"{path}.{key}" if path else key
        if key not in d:
            self.fail(p, "missing")
            return None
        if isinstance(v, bool) or not isinstance(v, (int, float)) or (integer and not isinstance(v, int)):
            self.fail(p, f"expected {'an integer' if integer else 'a number'}, got {v!r}")
            return None
        if not math.isfinite(v):
            self.fail(p, f"must be finite, got {v!r}")
            return None
        if lo is not None and v < lo:
            self.fail(p, f"must be >= {lo}, got {v!r}")
            return None
        return v

    def vec(self, d: dict, key: str, path: str, n: int, integer: bool = False):
        v = d.get(key)
        p = f"{path}.{key}"
        if not isinstance(v, (list, tuple)) or len(v) != n:
            self.fail(p, f"expected a list of {n} numbers, got {v!r}")
            return None
        out = []
        for i, x in enumerate(v):
            if isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x):
                self.fail(f"{p}[{i}]", f"expected a finite number, got {x!r}")
                return None
            if integer and (not isinstance(x, int) or not 0 <= x <= 255):
                self.fail(f"{p}[{i}]", f"expected an integer 0..255, got {x!r}")
                return None
            out.append(x)
        return tuple(out)

    def choice(self, d: dict, key: str, path: str, options):
        v = d.get(key)
        if v not in options:
            self.fail(f"{path}.{key}", f"expected one of {list(options)}, got {v!r}")
            return None
        return v

    def rect(self, d: dict, key: str, path: str):
        r = self.vec(d, key, path, 4)
        if r is not None and (r[2] <= r[0] or r[3] <= r[1]):
            self.fail(f"{path}.{key}", f"x1 must exceed x0 and y1 exceed y0, got {list(r)}")
            return None
        return r

    def items(self, d: dict, key: str):
        v = d.get(key)
        if not isinstance(v, list):
            self.fail(key, f"expected a list, got {type(v).__name__}")
            return []
        return v


def spec_from_dict(data) -> HouseSpec:
    """Build a HouseSpec from parsed JSON, raising SpecError that lists every bad field."""
    c = _Checker()
    if not isinstance(data, dict):
        raise SpecError([f"top level: expected an object, got {type(data).__name__}"])
    version = data.get("version")
    if version != SPEC_VERSION:
        raise SpecError([f"version: this build reads version {SPEC_VERSION}, got {version!r}"])
    seed = c.num(data, "seed", "", integer=True)
    n_floors = c.num(data, "n_floors", "", lo=1, integer=True)
    wall_height = c.num(data, "wall_height", "", lo=1.0)
    storey = c.num(data, "storey_height", "", lo=1.0)
    footprint = c.rect(data, "footprint", "house")

    materials = []
    for i, m in enumerate(c.items(data, "materials")):
        p = f"materials[{i}]"
        if not isinstance(m, dict):
            c.fail(p, "expected an object")
            continue
        materials.append(Material(
            kind=c.choice(m, "kind", p, MATERIAL_KINDS), color_a=c.vec(m, "color_a", p, 3, integer=True),
            color_b=c.vec(m, "color_b", p, 3, integer=True), scale=c.num(m, "scale", p, lo=0.01),
            seed=c.num(m, "seed", p, integer=True)))
    n_mat = len(materials)

    def material_ref(d, key, p):
        v = c.num(d, key, p, lo=0, integer=True)
        if v is not None and v >= n_mat:
            c.fail(f"{p}.{key}", f"refers to material {v} but there are {n_mat}")
        return v

    def floor_ref(d, key, p):
        v = c.num(d, key, p, lo=0, integer=True)
        if v is not None and n_floors is not None and v >= n_floors:
            c.fail(f"{p}.{key}", f"floor {v} but the house has {n_floors}")
        return v

    rooms = []
    for i, r in enumerate(c.items(data, "rooms")):
        p = f"rooms[{i}]"
        if not isinstance(r, dict):
            c.fail(p, "expected an object")
            continue
        kind = r.get("kind")
        if not isinstance(kind, str):
            c.fail(f"{p}.kind", f"expected a string, got {kind!r}")
        rooms.append(Room(
            id=c.num(r, "id", p, lo=0, integer=True), floor=floor_ref(r, "floor", p), kind=kind,
            rect=c.rect(r, "rect", p), floor_material=material_ref(r, "floor_material", p),
            wall_material=material_ref(r, "wall_material", p),
            ceiling_material=material_ref(r, "ceiling_material", p)))
    if not rooms and not c.problems:
        c.fail("rooms", "a house needs at least one room")

    solids = []
    for i, s in enumerate(c.items(data, "solids")):
        p = f"solids[{i}]"
        if not isinstance(s, dict):
            c.fail(p, "expected an object")
            continue
        lo, hi = c.vec(s, "lo", p, 3), c.vec(s, "hi", p, 3)
        if lo and hi and any(h <= l for l, h in zip(lo, hi)):
            c.fail(p, f"hi must exceed lo on every axis, got lo={list(lo)} hi={list(hi)}")
        collides = s.get("collides")
        if not isinstance(collides, bool):
            c.fail(f"{p}.collides", f"expected true or false, got {collides!r}")
        faces = s.get("faces", [])
        if not isinstance(faces, list) or any(f not in FACES for f in faces):
            c.fail(f"{p}.faces", f"expected a list drawn from {list(FACES)}, got {faces!r}")
            faces = []
        solids.append(Solid(shape=c.choice(s, "shape", p, SHAPES), lo=lo, hi=hi,
                            material=material_ref(s, "material", p), collides=collides,
                            kind=str(s.get("kind", "furniture")), faces=tuple(faces)))

    stairs = []
    for i, s in enumerate(c.items(data, "stairs")):
        p = f"stairs[{i}]"
        if not isinstance(s, dict):
            c.fail(p, "expected an object")
            continue
        direction = s.get("direction")
        if direction not in (1, -1):
            c.fail(f"{p}.direction", f"expected 1 or -1, got {direction!r}")
        fl = floor_ref(s, "floor_low", p)
        if fl is not None and n_floors is not None and fl + 1 >= n_floors:
            c.fail(f"{p}.floor_low", f"stairs from floor {fl} need a floor above it; the house has {n_floors}")
        stairs.append(Stairs(rect=c.rect(s, "rect", p), axis=c.choice(s, "axis", p, AXES), direction=direction,
                             floor_low=fl, material=material_ref(s, "material", p)))

    st = data.get("start")
    start = None
    if not isinstance(st, dict):
        c.fail("start", "expected an object with x, y, floor, yaw")
    else:
        start = Pose(x=c.num(st, "x", "start"), y=c.num(st, "y", "start"), floor=floor_ref(st, "floor", "start"),
                     yaw=c.num(st, "yaw", "start"))
    meta = data.get("meta", {})
    if not isinstance(meta, dict):
        c.fail("meta", "expected an object")
    if c.problems:
        raise SpecError(c.problems)
    return HouseSpec(seed=seed, n_floors=n_floors, wall_height=wall_height, storey_height=storey,
                     footprint=footprint, materials=tuple(materials), rooms=tuple(rooms), solids=tuple(solids),
                     stairs=tuple(stairs), start=start, version=version, meta=meta)


WALL_T = 0.05
"""Wall panel thickness (m): each room lines its own side of a shared wall."""


def stair_walls_2d(st: Stairs) -> list[tuple[float, float, float, float]]:
    """The two walls flanking a flight (x0, y0, x1, y1), the only obstacles while on the stairs."""
    x0, y0, x1, y1 = st.rect
    if st.axis == "x":
        return [(x0, y0, x1, y0 + WALL_T), (x0, y1 - WALL_T, x1, y1)]
    return [(x0, y0, x0 + WALL_T, y1), (x1 - WALL_T, y0, x1, y1)]
