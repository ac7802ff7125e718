"""`selfnav house show`: a house for people to look at: its spec, a strip of first-person views and a top-down map
per floor."""

from __future__ import annotations

import os

import numpy as np
from PIL import Image

from selfnav.sim.env import HouseEnv
from selfnav.sim.topdown import top_down_map


def house_show(house, out: str, width: int = 160, height: int = 120, n_rooms: int | None = None, n_floors: int = 1,
               n_views: int = 8) -> dict:
    """Write spec.json, views.png (the entrance, then random navigable poses, which are marked on the maps) and
    map_floor<k>.png into `out`; returns a summary of the house and the files written."""
    env = HouseEnv(house, width=width, height=height, n_rooms=n_rooms, n_floors=n_floors)
    os.makedirs(out, exist_ok=True)
    spec = env.spec_house
    spec.save(os.path.join(out, "spec.json"))
    geo = env.geometry
    rng = np.random.default_rng(spec.seed)
    obs, _ = env.reset()
    views = [obs]
    goals = env.sample_goal_states(rng, max(0, n_views - 1))
    views += [env.render_view(state, yaw) for state, yaw in goals]
    marks = [(state.x, state.y, (240, 80, 40)) for state, _ in goals]
    cols = min(len(views), 4)
    rows = [np.concatenate(views[i:i + cols] + [np.zeros_like(views[0])] * (cols - len(views[i:i + cols])), 1)
            for i in range(0, len(views), cols)]
    Image.fromarray(np.concatenate(rows, 0)).save(os.path.join(out, "views.png"))
    written = ["spec.json", "views.png"]
    for fl in range(spec.n_floors):
        on_floor = [m for m, (st, _) in zip(marks, goals) if geo.floor_of(geo.height(st)) == fl]
        top_down_map(geo, fl, points=on_floor).save(os.path.join(out, f"map_floor{fl}.png"))
        written.append(f"map_floor{fl}.png")
    env.close()
    return {"seed": spec.seed, "floors": spec.n_floors, "rooms": len(spec.rooms), "solids": len(spec.solids),
            "footprint_m": spec.footprint, "navigable_m2": round(float(geo.reachable.sum()) * geo.res ** 2, 1),
            "inferred_floor_heights": geo.floor_heights(), "files": written}
