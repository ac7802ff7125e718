"""TinyRenderer's slow views, before and after `World.eye_xy` (the camera moved back a millimetre where a mesh vertex
lies right under or over the eye).

Walks HOUSES at random (uniform actions, the cpu preset's env, a reset every RESET steps, 0 for none) for STEPS
steps each, and adds AT_VERTICES poses right over floor vertices (free cells, headings multiples of 45°). At every pose it asks whether the fix moves the eye (a "hit": a vertex within VERTEX_CLEARANCE of the
eye's vertical line) and whether a vertex lies within VERTEX_CLEARANCE of the plane through the eye square to the
view but not under it (a "plane" pose: the wider rule first tried). Every pose is rendered with the fix, timed; the
other poses are rendered again without it (each first on every other pose), and must give the same image; up to SLOW
hit poses and SLOW plane poses a house are rendered without it (a hit can take seconds at 90 degrees, minutes at
120). Prints per house and in all: hits and plane poses per 1000 steps, render time a step with and without the check
(the ratio is its cost), the slowest render with the fix, how many of the renders without it took over 0.1 s.

    python docs/results/render_stall/bench.py [--houses 2,5,14] [--steps 3000] [--reset 300] [--hfov 90] [--slow 3]
        [--at-vertices 0]
"""
import argparse
import time

import numpy as np

from selfnav.agent.config import preset
from selfnav.sim.env import make_env
from selfnav.sim.geometry import AgentState
from selfnav.sim.world import VERTEX_CLEARANCE, house_meshes


def walk(env, steps, reset, rng):
    base = env.unwrapped
    env.reset(seed=0)
    poses = []
    for t in range(steps):
        if reset and t and t % reset == 0:
            env.reset()
        env.step(int(rng.integers(3)))
        poses.append((base.state.x, base.state.y, base.geometry.height(base.state), base.yaw))
    return poses


def vertex_poses(env, n, rng):
    """n poses right over floor vertices the body can stand on (free cells of floor 0), facing a multiple of 45°."""
    base = env.unwrapped
    geo = base.geometry
    pts = sorted({(vx, vy) for m in house_meshes(base.world.spec).values() for vx, vy, vz in m.v if abs(vz) < 1e-9})
    free = [q for q in pts if geo.state_node(AgentState(q[0], q[1], 0)) is not None]
    pick = rng.permutation(len(free))[:n]
    return [(free[i][0], free[i][1], 0.0, float(rng.integers(-3, 5)) * np.pi / 4) for i in pick]


def timed(fn, *a):
    t = time.perf_counter()
    out = fn(*a)
    return out, time.perf_counter() - t


def on_plane(vertices_xy, x, y, yaw):
    """A vertex within VERTEX_CLEARANCE of the plane through (x, y) square to the view, not under the eye."""
    d = vertices_xy - (x, y)
    depth = np.abs(d @ (np.cos(yaw), np.sin(yaw)))
    return bool(((depth < VERTEX_CLEARANCE) & (np.hypot(d[:, 0], d[:, 1]) >= VERTEX_CLEARANCE)).any())


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--houses", default="2,5,14")
    ap.add_argument("--steps", type=int, default=3000)
    ap.add_argument("--reset", type=int, default=300, help="steps between resets to the entrance; 0: never")
    ap.add_argument("--hfov", type=float, default=90.0)
    ap.add_argument("--at-vertices", type=int, default=0, help="poses right over floor vertices, added to the walk's")
    ap.add_argument("--slow", type=int, default=3, help="hit and plane poses rendered without the fix, at most, a house")
    a = ap.parse_args()
    cfg = preset("cpu")
    cfg.env.hfov_deg = a.hfov
    tot = dict(steps=0, hits=0, planes=0, fixed=0.0, plain=0.0, slow_hit=0, hit_tried=0, slow_plane=0, plane_tried=0)
    for h in [int(x) for x in a.houses.split(",")]:
        env = make_env(h, cfg, 10)
        w = env.unwrapped.world
        fixed_eye, plain_eye = w.eye_xy, (lambda x, y, yaw: (x, y))
        vertices_xy = np.array([v[:2] for m in house_meshes(w.spec).values() for v in m.v], float)
        rng = np.random.default_rng(h)
        poses = walk(env, a.steps, a.reset, rng) + vertex_poses(env, a.at_vertices, rng)
        hits, planes, fixed_t, plain_t, worst, hit_dt, plane_dt = 0, 0, 0.0, 0.0, 0.0, [], []
        for t, q in enumerate(poses):
            x, y, _, yaw = q
            if fixed_eye(x, y, yaw) != (x, y):
                hits += 1
                w.eye_xy = fixed_eye
                worst = max(worst, timed(w.render, *q)[1])
                if len(hit_dt) < a.slow:
                    w.eye_xy = plain_eye
                    hit_dt.append(timed(w.render, *q)[1])
                continue
            for eye in (fixed_eye, plain_eye)[::1 if t % 2 else -1]:  # each first on every other pose
                w.eye_xy = eye
                if eye is fixed_eye:
                    img, dt = timed(w.render, *q)
                else:
                    img0, dt0 = timed(w.render, *q)
            worst = max(worst, dt)
            if not np.array_equal(img, img0):
                raise SystemExit(f"house {h}: the fix changed the view at {q}, which it does not move")
            fixed_t, plain_t = fixed_t + dt, plain_t + dt0
            if on_plane(vertices_xy, x, y, yaw):
                planes += 1
                if len(plane_dt) < a.slow:
                    plane_dt.append(dt0)
        w.eye_xy = fixed_eye
        n = len(poses) - hits
        slow_hit, slow_plane = sum(dt > 0.1 for dt in hit_dt), sum(dt > 0.1 for dt in plane_dt)
        print(f"house {h}: {hits} hits, {planes} plane poses in {len(poses)} steps; render with the check "
              f"{1e3 * fixed_t / n:.3f} ms, without {1e3 * plain_t / n:.3f} ms a step on the {n} poses it leaves "
              f"(ratio {fixed_t / plain_t:.3f}); slowest with the fix {1e3 * worst:.1f} ms; without it, "
              f"{slow_hit} of {len(hit_dt)} hits over 0.1 s"
              + (f" ({', '.join(f'{dt:.2f} s' for dt in hit_dt if dt > 0.1)})" if slow_hit else "")
              + f", {slow_plane} of {len(plane_dt)} plane poses", flush=True)
        for k, v in dict(steps=len(poses), hits=hits, planes=planes, fixed=fixed_t, plain=plain_t, slow_hit=slow_hit,
                         hit_tried=len(hit_dt), slow_plane=slow_plane, plane_tried=len(plane_dt)).items():
            tot[k] += v
        env.close()
    print(f"all: {tot['hits']} hits ({1000 * tot['hits'] / tot['steps']:.2f} per 1000 steps), {tot['planes']} plane "
          f"poses ({1000 * tot['planes'] / tot['steps']:.1f} per 1000); render time with the check / without on the "
          f"poses it leaves: {tot['fixed'] / tot['plain']:.3f}; without the fix {tot['slow_hit']} of "
          f"{tot['hit_tried']} hits and {tot['slow_plane']} of {tot['plane_tried']} plane poses took over 0.1 s")


if __name__ == "__main__":
    main()
