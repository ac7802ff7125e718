import json

import pytest

from selfnav.sim.housegen import generate_house
from selfnav.sim.houses import HouseSpec, SpecError


def test_same_seed_same_spec_and_round_trip():
    a, b = generate_house(7), generate_house(7)
    assert a.to_json() == b.to_json()
    assert HouseSpec.from_json(a.to_json()) == a
    assert generate_house(8).to_json() != a.to_json()


def test_default_sizes_doors_and_walls():
    for seed in range(6):
        spec = generate_house(seed)
        assert 5 <= len(spec.rooms) <= 8
        assert spec.wall_height == 2.5
        kinds = {r.kind for r in spec.rooms}
        assert "corridor" in kinds
        lintels = [s for s in spec.solids if s.kind == "lintel"]
        widths = {round(max(s.hi[0] - s.lo[0], s.hi[1] - s.lo[1]), 3) for s in lintels}
        assert widths and all(0.9 - 1e-6 <= w <= 1.2 + 1e-6 for w in widths), widths
        assert any(s.kind == "painting" for s in spec.solids) or any(s.kind == "landmark" for s in spec.solids)
        # several rooms share a texture: views are not trivially unique
        wall_mats = [r.wall_material for r in spec.rooms]
        assert len(set(wall_mats)) < len(wall_mats) or len(wall_mats) <= 3


def test_seeds_that_once_failed_generate():
    """Seeds with a room too narrow for a painting used to raise (seed 4 at 5 rooms, the cpu preset's house size)."""
    for seed, rooms in ((4, 5), (13, 5), (6, 4)):
        spec = generate_house(seed, n_rooms=rooms)
        assert len(spec.rooms) == rooms
        assert HouseSpec.from_json(spec.to_json()) == spec


def test_twelve_rooms_and_two_floors():
    big = generate_house(3, n_rooms=12)
    assert len(big.rooms) == 12
    two = generate_house(4, n_floors=2)
    assert two.n_floors == 2 and len(two.stairs) == 1
    assert {r.floor for r in two.rooms} == {0, 1}


def test_corrupt_spec_names_every_bad_field():
    d = json.loads(generate_house(1).to_json())
    d["rooms"][2]["rect"] = [3, 3, 1, 5]
    d["solids"][0]["material"] = 10_000
    d["solids"][1]["lo"] = ["a", 0, 0]
    d["start"]["floor"] = 3
    with pytest.raises(SpecError) as e:
        HouseSpec.from_json(json.dumps(d))
    msg = str(e.value)
    for field in ("rooms[2].rect", "solids[0].material", "solids[1].lo[0]", "start.floor"):
        assert field in msg, msg
    assert len(e.value.problems) == 4


def test_not_json_and_wrong_version_rejected():
    with pytest.raises(SpecError, match="not JSON"):
        HouseSpec.from_json("{nope")
    d = json.loads(generate_house(1).to_json())
    d["version"] = 99
    with pytest.raises(SpecError, match="version"):
        HouseSpec.from_json(json.dumps(d))
