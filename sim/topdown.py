"""Top-down maps of a house for humans: rooms, walls, furniture, stairs, the navigable grid, paths and the agent."""

from __future__ import annotations

import math

import numpy as np
from PIL import Image, ImageDraw

from selfnav.sim.geometry import HouseGeometry

PX_PER_M = 40


def top_down_map(geo: HouseGeometry, floor: int = 0, path=None, agent=None, points=None,
                 px_per_m: int = PX_PER_M) -> Image.Image:
    """An RGB map of one floor. path: [(x, y)]; agent: (x, y, yaw); points: [(x, y, (r, g, b))]."""
    spec = geo.spec
    fx0, fy0, fx1, fy1 = spec.footprint
    w, h = int((fx1 - fx0) * px_per_m) + 1, int((fy1 - fy0) * px_per_m) + 1
    img = Image.new("RGB", (w, h), (30, 30, 30))
    d = ImageDraw.Draw(img)

    def px(x, y):  # y up in the world, down in the image
        return (x - fx0) * px_per_m, (fy1 - y) * px_per_m

    def rect(r, **kw):
        (a, b), (c, e) = px(r[0], r[3]), px(r[2], r[1])
        d.rectangle([a, b, c, e], **kw)

    for room in spec.rooms:
        if room.floor == floor:
            col = tuple(int(v) for v in spec.materials[room.floor_material].color_a)
            rect(room.rect, fill=tuple(int(0.5 * v + 90) for v in col))
    free = geo.reachable[geo.floor_layer(floor)]  # [nx, ny]
    ov = np.zeros((h, w, 4), np.uint8)
    ii, jj = np.nonzero(free)
    for i, j in zip(ii, jj):
        x0, y0 = px(fx0 + i * geo.res, fy0 + (j + 1) * geo.res)
        ov[int(y0):int(y0 + geo.res * px_per_m), int(x0):int(x0 + geo.res * px_per_m)] = (255, 255, 255, 40)
    img = Image.alpha_composite(img.convert("RGBA"), Image.fromarray(ov)).convert("RGB")
    d = ImageDraw.Draw(img)
    z0, z1 = spec.floor_z(floor), spec.floor_z(floor) + spec.wall_height
    for s in spec.solids:
        if not (s.lo[2] < z1 and s.hi[2] > z0) or s.kind in ("lintel",):
            continue
        colour = {"wall": (20, 20, 20), "railing": (90, 60, 30), "step": (170, 140, 100), "painting": (220, 60, 160),
                  "door": (140, 80, 40)}.get(s.kind, (80, 110, 170) if s.collides else (120, 170, 120))
        if s.shape == "box":
            rect((s.lo[0], s.lo[1], s.hi[0], s.hi[1]), fill=colour)
        else:
            (a, b), (c, e) = px(s.lo[0], s.hi[1]), px(s.hi[0], s.lo[1])
            d.ellipse([a, b, c, e], fill=colour)
    for st in spec.stairs:
        if floor in (st.floor_low, st.floor_low + 1):
            rect(st.rect, outline=(250, 200, 60), width=2)
    if floor == spec.start.floor:
        sx, sy = px(spec.start.x, spec.start.y)
        d.rectangle([sx - 5, sy - 5, sx + 5, sy + 5], outline=(0, 220, 0), width=2)
    if path is not None and len(path) > 1:
        d.line([px(x, y) for x, y in path], fill=(230, 60, 40), width=2)
    for x, y, c in points or []:
        cx, cy = px(x, y)
        d.ellipse([cx - 4, cy - 4, cx + 4, cy + 4], fill=tuple(c))
    if agent is not None:
        x, y, yaw = agent
        cx, cy = px(x, y)
        r = geo.radius * px_per_m
        d.ellipse([cx - r, cy - r, cx + r, cy + r], fill=(250, 220, 0))
        d.line([cx, cy, cx + 2 * r * math.cos(yaw), cy - 2 * r * math.sin(yaw)], fill=(0, 0, 0), width=2)
    return img
