"""Builds a HouseSpec in PyBullet and renders first-person RGB views.

Every surface that shares a material is merged into one textured mesh (UVs in world metres / material scale, so
patterns keep their real size), which keeps the body count, and so the render cost, low. The render client holds
visuals only; `collision_client()` builds the same solids as PyBullet collision shapes for checking.
"""

from __future__ import annotations

import math
import os
import tempfile
from collections import defaultdict

import numpy as np
from PIL import Image

from selfnav.sim.bullet import pybullet as p
from selfnav.sim.houses import HouseSpec
from selfnav.sim.textures import make_texture

EYE_HEIGHT = 1.25
MAX_VERTS = 6000  # per visual mesh
TILE = 1.0  # metres: the largest quad side (floors and ceilings; the width of wall tiles)
# TinyRenderer takes seconds to minutes for one view when a mesh vertex lies right under or over the eye (its depth
# and its offset across the view both round to 0 in float32; measured in docs/results/render_stall/). Such an eye is
# moved back along the view by EYE_NUDGE until every vertex is at least VERTEX_CLEARANCE from its vertical line.
VERTEX_CLEARANCE = 1e-4  # metres
EYE_NUDGE = 1e-3  # metres


def _bilerp(c, u, v):
    return (c[0] * (1 - u) + c[1] * u) * (1 - v) + (c[3] * (1 - u) + c[2] * u) * v


class _Mesh:
    def __init__(self):
        self.v, self.n, self.uv, self.idx = [], [], [], []

    def quad(self, corners, normal, scale, max_side=(TILE, TILE)):
        """corners: 4 points counter-clockwise seen from the side `normal` points to. Large quads are split into
        tiles of at most `max_side` metres: TinyRenderer drops whole triangles that cross the near plane, so small
        triangles keep the holes this leaves near the camera invisible."""
        c = np.asarray(corners, float)
        nu = max(1, int(math.ceil(np.linalg.norm(c[1] - c[0]) / max_side[0])))
        nv = max(1, int(math.ceil(np.linalg.norm(c[3] - c[0]) / max_side[1])))
        if nu > 1 or nv > 1:
            for a in range(nu):
                for b in range(nv):
                    p = [_bilerp(c, (a + da) / nu, (b + db) / nv) for da, db in ((0, 0), (1, 0), (1, 1), (0, 1))]
                    self.quad(p, normal, scale, max_side)
            return
        base = len(self.v)
        nrm = np.asarray(normal, float)
        # UVs: project onto the two world axes the face spans
        axes = [k for k in range(3) if abs(nrm[k]) < 0.5]
        for c in corners:
            self.v.append(list(map(float, c)))
            self.n.append(list(nrm))
            self.uv.append([c[axes[0]] / scale, c[axes[1]] / scale])
        self.idx += [base, base + 1, base + 2, base, base + 2, base + 3]

    def tri_fan(self, pts, normal, scale, centre):
        base = len(self.v)
        for c in [centre] + pts:
            self.v.append(list(map(float, c)))
            self.n.append(list(normal))
            self.uv.append([c[0] / scale, c[1] / scale])
        for k in range(len(pts)):
            self.idx += [base, base + 1 + k, base + 1 + (k + 1) % len(pts)]


def _box(mesh: _Mesh, lo, hi, scale, faces=("+x", "-x", "+y", "-y", "+z")):
    x0, y0, z0 = lo
    x1, y1, z1 = hi
    if "+z" in faces:
        mesh.quad([(x0, y0, z1), (x1, y0, z1), (x1, y1, z1), (x0, y1, z1)], (0, 0, 1), scale)
    if "-z" in faces:
        mesh.quad([(x0, y0, z0), (x0, y1, z0), (x1, y1, z0), (x1, y0, z0)], (0, 0, -1), scale)
    # vertical faces are tiled along their width only: the near-plane drop-out is a horizontal matter
    if "-y" in faces:
        mesh.quad([(x0, y0, z0), (x1, y0, z0), (x1, y0, z1), (x0, y0, z1)], (0, -1, 0), scale, (TILE, 99))
    if "+y" in faces:
        mesh.quad([(x1, y1, z0), (x0, y1, z0), (x0, y1, z1), (x1, y1, z1)], (0, 1, 0), scale, (TILE, 99))
    if "-x" in faces:
        mesh.quad([(x0, y1, z0), (x0, y0, z0), (x0, y0, z1), (x0, y1, z1)], (-1, 0, 0), scale, (TILE, 99))
    if "+x" in faces:
        mesh.quad([(x1, y0, z0), (x1, y1, z0), (x1, y1, z1), (x1, y0, z1)], (1, 0, 0), scale, (TILE, 99))


def _cylinder(mesh: _Mesh, lo, hi, scale, sides=8):
    cx, cy = (lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2
    r = (hi[0] - lo[0]) / 2
    z0, z1 = lo[2], hi[2]
    ring = [(cx + r * math.cos(2 * math.pi * k / sides), cy + r * math.sin(2 * math.pi * k / sides))
            for k in range(sides)]
    for k in range(sides):
        (ax, ay), (bx, by) = ring[k], ring[(k + 1) % sides]
        mid = 2 * math.pi * (k + 0.5) / sides
        base = len(mesh.v)
        u0, u1 = k / sides * 2 * math.pi * r / scale, (k + 1) / sides * 2 * math.pi * r / scale
        for (x, y, z), u in (((ax, ay, z0), u0), ((bx, by, z0), u1), ((bx, by, z1), u1), ((ax, ay, z1), u0)):
            mesh.v.append([x, y, z])
            mesh.n.append([math.cos(mid), math.sin(mid), 0.0])
            mesh.uv.append([u, z / scale])
        mesh.idx += [base, base + 1, base + 2, base, base + 2, base + 3]
    mesh.tri_fan([(x, y, z1) for x, y in ring], (0, 0, 1), scale, (cx, cy, z1))


def _sphere(mesh: _Mesh, lo, hi, scale, rings=4, sides=8):
    c = [(lo[k] + hi[k]) / 2 for k in range(3)]
    r = (hi[0] - lo[0]) / 2
    base = len(mesh.v)
    for a in range(rings + 1):
        th = math.pi * a / rings
        for b in range(sides + 1):
            ph = 2 * math.pi * b / sides
            n = (math.sin(th) * math.cos(ph), math.sin(th) * math.sin(ph), math.cos(th))
            mesh.v.append([c[0] + r * n[0], c[1] + r * n[1], c[2] + r * n[2]])
            mesh.n.append(list(n))
            mesh.uv.append([b / sides * 2 * math.pi * r / scale, a / rings * math.pi * r / scale])
    for a in range(rings):
        for b in range(sides):
            i0 = base + a * (sides + 1) + b
            i1 = i0 + sides + 1
            mesh.idx += [i0, i1, i0 + 1, i0 + 1, i1, i1 + 1]


def _rect_minus(r, hole):
    """Rectangle r minus rectangle hole, as up to four rectangles."""
    x0, y0, x1, y1 = r
    hx0, hy0, hx1, hy1 = max(hole[0], x0), max(hole[1], y0), min(hole[2], x1), min(hole[3], y1)
    if hx0 >= hx1 or hy0 >= hy1:
        return [r]
    out = [(x0, y0, hx0, y1), (hx1, y0, x1, y1), (hx0, y0, hx1, hy0), (hx0, hy1, hx1, y1)]
    return [q for q in out if q[2] - q[0] > 1e-6 and q[3] - q[1] > 1e-6]


def house_meshes(spec: HouseSpec) -> dict[int, _Mesh]:
    """All visible geometry, grouped by material."""
    meshes: dict[int, _Mesh] = defaultdict(_Mesh)
    scale = lambda m: spec.materials[m].scale  # noqa: E731
    for room in spec.rooms:
        z = spec.floor_z(room.floor)
        floors, ceilings = [room.rect], [room.rect]
        for st in spec.stairs:
            if room.floor == st.floor_low + 1:
                floors = [q for f in floors for q in _rect_minus(f, st.rect)]
            if room.floor == st.floor_low:
                ceilings = [q for f in ceilings for q in _rect_minus(f, st.rect)]
        for x0, y0, x1, y1 in floors:
            meshes[room.floor_material].quad([(x0, y0, z), (x1, y0, z), (x1, y1, z), (x0, y1, z)], (0, 0, 1),
                                             scale(room.floor_material))
        zc = z + spec.wall_height
        for x0, y0, x1, y1 in ceilings:
            meshes[room.ceiling_material].quad([(x0, y0, zc), (x0, y1, zc), (x1, y1, zc), (x1, y0, zc)],
                                               (0, 0, -1), scale(room.ceiling_material))
    for s in spec.solids:
        mesh, sc = meshes[s.material], scale(s.material)
        if s.shape == "box":
            faces = s.faces or (("+x", "-x", "+y", "-y", "+z") + (("-z",) if s.kind in ("lintel", "railing") else ()))
            _box(mesh, s.lo, s.hi, sc, faces)
        elif s.shape == "cylinder":
            _cylinder(mesh, s.lo, s.hi, sc)
        else:
            _sphere(mesh, s.lo, s.hi, sc)
    return meshes


def _write_obj(path: str, verts, uvs, normals, tris) -> None:
    """A triangle mesh as a Wavefront OBJ file (1-based indices; vertex, texture and normal share an index)."""
    lines = [f"v {x:.6f} {y:.6f} {z:.6f}" for x, y, z in verts]
    lines += [f"vt {u:.6f} {v:.6f}" for u, v in uvs]
    lines += [f"vn {x:.6f} {y:.6f} {z:.6f}" for x, y, z in normals]
    lines += ["f " + " ".join(f"{i + 1}/{i + 1}/{i + 1}" for i in tris[t:t + 3]) for t in range(0, len(tris), 3)]
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


class World:
    """One house in its own PyBullet client, rendering RGB views at any pose."""

    def __init__(self, spec: HouseSpec, width: int = 160, height: int = 120, hfov_deg: float = 90.0,
                 renderer: str = "tiny", texture_dir: str | None = None):
        if renderer not in ("tiny", "egl"):
            raise ValueError(f"renderer must be 'tiny' or 'egl', got {renderer!r}")
        self.spec = spec
        self.width, self.height, self.hfov_deg = width, height, float(hfov_deg)
        self.client = p.connect(p.DIRECT)
        self._renderer = p.ER_TINY_RENDERER
        if renderer == "egl":
            import pkgutil
            egl = pkgutil.get_loader("eglRenderer")
            if egl is None or p.loadPlugin(egl.get_filename(), "_eglRendererPlugin", physicsClientId=self.client) < 0:
                raise RuntimeError("EGL renderer plugin could not be loaded on this host")
            self._renderer = p.ER_BULLET_HARDWARE_OPENGL
        vfov = 2 * math.degrees(math.atan(math.tan(math.radians(hfov_deg) / 2) * height / width))
        self._proj = p.computeProjectionMatrixFOV(vfov, width / height, 0.05, 40.0, physicsClientId=self.client)
        self._own_tex_dir = texture_dir is None
        self._tex_dir = texture_dir or tempfile.mkdtemp(prefix="selfnav-tex-")
        self._vertex_cells: dict[tuple[int, int], list[tuple[float, float]]] = {}
        self._build()

    def _build(self):
        cid = self.client
        meshes = sorted(house_meshes(self.spec).items())
        cells = defaultdict(list)
        for _, mesh in meshes:
            for vx, vy, _ in mesh.v:
                cells[math.floor(vx / VERTEX_CLEARANCE), math.floor(vy / VERTEX_CLEARANCE)].append((vx, vy))
        self._vertex_cells = dict(cells)
        for mat_id, mesh in meshes:
            path = os.path.join(self._tex_dir, f"m{mat_id}_{self.spec.materials[mat_id].seed}.png")
            if not os.path.exists(path):
                Image.fromarray(make_texture(self.spec.materials[mat_id])).save(path)
            tex = p.loadTexture(path, physicsClientId=cid)
            for k in range(0, len(mesh.idx), MAX_VERTS // 4 * 6):  # chunks of whole quads
                idx = mesh.idx[k:k + MAX_VERTS // 4 * 6]
                used = sorted(set(idx))
                remap = {o: n for n, o in enumerate(used)}
                verts, uvs, normals = [mesh.v[i] for i in used], [mesh.uv[i] for i in used], [mesh.n[i] for i in used]
                tris = [remap[i] for i in idx]
                if self._renderer == p.ER_TINY_RENDERER:
                    vs = p.createVisualShape(p.GEOM_MESH, vertices=verts, indices=tris, uvs=uvs, normals=normals,
                                             physicsClientId=cid)
                else:  # the EGL plugin crashes on meshes given as arrays: it loads them from a file
                    obj = os.path.join(self._tex_dir, f"mesh{mat_id}_{k}.obj")
                    _write_obj(obj, verts, uvs, normals, tris)
                    vs = p.createVisualShape(p.GEOM_MESH, fileName=obj, physicsClientId=cid)
                body = p.createMultiBody(0, -1, vs, physicsClientId=cid)
                p.changeVisualShape(body, -1, textureUniqueId=tex, rgbaColor=[1, 1, 1, 1], physicsClientId=cid)

    def render(self, x: float, y: float, z: float, yaw: float) -> np.ndarray:
        """[H, W, 3] uint8 RGB seen from a body standing at (x, y) on height z, facing yaw."""
        (ex, ey), c, s = self.eye_xy(x, y, yaw), math.cos(yaw), math.sin(yaw)
        eye = (ex, ey, z + EYE_HEIGHT)
        target = (ex + c, ey + s, z + EYE_HEIGHT)
        view = p.computeViewMatrix(eye, target, (0, 0, 1), physicsClientId=self.client)
        _, _, rgba, _, _ = p.getCameraImage(self.width, self.height, view, self._proj, renderer=self._renderer,
                                            lightDirection=(0.4, 0.3, 1.0), lightColor=(1, 1, 1),
                                            lightAmbientCoeff=0.55, lightDiffuseCoeff=0.45, lightSpecularCoeff=0.0,
                                            shadow=0, flags=p.ER_NO_SEGMENTATION_MASK, physicsClientId=self.client)
        return np.asarray(rgba, np.uint8).reshape(self.height, self.width, 4)[:, :, :3].copy()

    def eye_xy(self, x: float, y: float, yaw: float) -> tuple[float, float]:
        """Where the camera stands for a body at (x, y) facing yaw: (x, y) itself, unless a vertex of the house lies
        within VERTEX_CLEARANCE of the vertical line through it (right under or over the eye: the renderer's
        pathological case); then the point EYE_NUDGE (or a few times that) behind it, the first with every vertex
        clear (or, were none, the clearest of eight)."""
        c, s = math.cos(yaw), math.sin(yaw)
        clear = []
        for k in range(8):
            clear.append(self._nearest_vertex_xy(x - k * EYE_NUDGE * c, y - k * EYE_NUDGE * s))
            if clear[-1] >= VERTEX_CLEARANCE:
                break
        k = len(clear) - 1 if clear[-1] >= VERTEX_CLEARANCE else int(np.argmax(clear))
        return (x, y) if k == 0 else (x - k * EYE_NUDGE * c, y - k * EYE_NUDGE * s)

    def _nearest_vertex_xy(self, x: float, y: float) -> float:
        """The horizontal distance from (x, y) to the nearest mesh vertex, or VERTEX_CLEARANCE where none is nearer
        (looked up in the vertices' grid of VERTEX_CLEARANCE cells: only the 3 x 3 cells around (x, y) can hold one)."""
        i, j = math.floor(x / VERTEX_CLEARANCE), math.floor(y / VERTEX_CLEARANCE)
        best = VERTEX_CLEARANCE
        for di in (-1, 0, 1):
            for dj in (-1, 0, 1):
                for vx, vy in self._vertex_cells.get((i + di, j + dj), ()):
                    best = min(best, math.hypot(vx - x, vy - y))
        return best

    def close(self):
        if self.client is not None:
            p.disconnect(self.client)
            self.client = None
        if self._own_tex_dir:
            import shutil
            shutil.rmtree(self._tex_dir, ignore_errors=True)

    def __del__(self):
        try:
            self.close()
        except Exception:
            pass


def collision_client(spec: HouseSpec) -> int:
    """A separate PyBullet client holding every colliding solid as a collision shape (for cross-checks)."""
    cid = p.connect(p.DIRECT)
    for s in spec.solids:
        if not s.collides:
            continue
        c = [(s.lo[k] + s.hi[k]) / 2 for k in range(3)]
        if s.shape == "box":
            cs = p.createCollisionShape(p.GEOM_BOX, halfExtents=[(s.hi[k] - s.lo[k]) / 2 for k in range(3)],
                                        physicsClientId=cid)
        elif s.shape == "cylinder":
            cs = p.createCollisionShape(p.GEOM_CYLINDER, radius=(s.hi[0] - s.lo[0]) / 2, height=s.hi[2] - s.lo[2],
                                        physicsClientId=cid)
        else:
            cs = p.createCollisionShape(p.GEOM_SPHERE, radius=(s.hi[0] - s.lo[0]) / 2, physicsClientId=cid)
        p.createMultiBody(0, cs, -1, basePosition=c, physicsClientId=cid)
    return cid
