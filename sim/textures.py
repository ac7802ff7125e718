"""Procedural textures: wallpapers, tiles, wood, carpet, brick, paintings, as uint8 RGB arrays.

Each is a pure function of a Material, so the same spec always paints the same house.
"""

from __future__ import annotations

import numpy as np

from selfnav.sim.houses import Material

SIZE = 128


def _mix(a, b, t):
    t = np.clip(t, 0, 1)[..., None]
    return np.asarray(a, float) * (1 - t) + np.asarray(b, float) * t


def _noise(rng, size, cells):
    """Smooth value noise in [0, 1] (bilinear upsampling of a random lattice, tileable)."""
    g = rng.random((cells, cells))
    idx = np.arange(size) * cells / size
    i0 = idx.astype(int)
    f = idx - i0
    i1 = (i0 + 1) % cells
    f = f * f * (3 - 2 * f)
    a = g[i0][:, i0] * (1 - f)[None, :] + g[i0][:, i1] * f[None, :]
    b = g[i1][:, i0] * (1 - f)[None, :] + g[i1][:, i1] * f[None, :]
    return a * (1 - f)[:, None] + b * f[:, None]


def make_texture(m: Material, size: int = SIZE) -> np.ndarray:
    """[size, size, 3] uint8 for one material; tileable so that UV repeats show no seams."""
    rng = np.random.default_rng(m.seed)
    y, x = np.mgrid[0:size, 0:size] / size
    a, b = m.color_a, m.color_b
    n = _noise(rng, size, 8)
    if m.kind == "plain":
        img = _mix(a, b, 0.15 * n)
    elif m.kind == "stripes":
        k = int(rng.integers(3, 9))
        band = (np.sin(2 * np.pi * k * x) > rng.uniform(-0.5, 0.5)).astype(float)
        img = _mix(a, b, 0.8 * band + 0.1 * n)
    elif m.kind == "damask":
        k = int(rng.integers(3, 7))
        u, v = (x * k) % 1 - 0.5, (y * k) % 1 - 0.5
        blob = (np.abs(u) + np.abs(v) < 0.3).astype(float) * 0.7 + (u * u + v * v < 0.02) * 0.3
        img = _mix(a, b, blob + 0.1 * n)
    elif m.kind == "tiles":
        k = int(rng.integers(2, 6))
        u, v = (x * k) % 1, (y * k) % 1
        grout = ((u < 0.05) | (v < 0.05)).astype(float)
        checker = ((np.floor(x * k) + np.floor(y * k)) % 2) * rng.uniform(0, 0.4)
        img = _mix(_mix(a, b, checker + 0.1 * n), (60, 60, 60), grout * 0.8)
    elif m.kind == "wood":
        k = int(rng.integers(3, 7))
        plank = np.floor(y * k)
        offs = rng.random(k)[plank.astype(int) % k]
        grain = 0.5 + 0.5 * np.sin(2 * np.pi * (x * 3 + offs * 7 + 2 * _noise(rng, size, 4)) * 4)
        seam = ((y * k) % 1 < 0.06).astype(float)
        img = _mix(_mix(a, b, 0.5 * grain + 0.3 * offs), (40, 25, 15), seam * 0.6)
    elif m.kind == "carpet":
        img = _mix(a, b, 0.6 * _noise(rng, size, 32) + 0.4 * _noise(rng, size, 8))
    elif m.kind == "brick":
        rows = 8
        r = np.floor(y * rows)
        u = (x * 4 + (r % 2) * 0.5) % 1
        mortar = (((y * rows) % 1 < 0.1) | (u < 0.05)).astype(float)
        tone = rng.random(64)[(r * 4 + np.floor(x * 4 + (r % 2) * 0.5)).astype(int) % 64]
        img = _mix(_mix(a, b, 0.4 * tone + 0.2 * n), (200, 200, 190), mortar)
    elif m.kind == "painting":
        img = np.zeros((size, size, 3))
        palette = rng.integers(0, 256, (5, 3))
        img[:] = palette[0]
        for c in palette[1:]:
            cx, cy, rad = rng.random(), rng.random(), rng.uniform(0.1, 0.35)
            if rng.random() < 0.5:
                mask = (x - cx) ** 2 + (y - cy) ** 2 < rad * rad
            else:
                mask = (np.abs(x - cx) < rad) & (np.abs(y - cy) < rad * 0.6)
            img[mask] = c
        frame = (x < 0.06) | (x > 0.94) | (y < 0.06) | (y > 0.94)
        img[frame] = (60, 40, 20)
    else:
        raise ValueError(f"unknown material kind {m.kind!r}")
    return np.clip(img, 0, 255).astype(np.uint8)
