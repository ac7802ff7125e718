"""Human-facing MCAP recordings of episodes, in Foxglove's schemas (foxglove-schemas-protobuf, written by
mcap-protobuf-support), so that Foxglove and Rerun's MCAP loader open them. The wire recording (mcap_record) stays
the one that replays into a learner; this one is for looking.

Topics (times are simulated: 0.1 s per step from the episode's start):
    /camera        foxglove.CompressedImage   the agent's view (PNG)
    /goal_image    foxglove.CompressedImage   the navigation goal's view, when it changes
    /pose          foxglove.PoseInFrame       the agent's ground-truth pose in frame "map" (metres, yaw)
    /scene         foxglove.SceneUpdate       walls and furniture (first message), SMB entries (spheres at the
                                              ground-truth places they were seen), memory-graph edges, the goal
    /step          selfnav.Step               action, reward by source, goal index, goal reached
    /log           foxglove.Log               episode start and end, goals set and reached
Metadata: "house" (the spec as JSON), "config" (the run's config as JSON), "versions" (selfnav and its libraries).
"""

from __future__ import annotations

import io
import json
import math
import os
import platform
from importlib.metadata import PackageNotFoundError, version

import numpy as np
from foxglove_schemas_protobuf.Color_pb2 import Color
from foxglove_schemas_protobuf.CompressedImage_pb2 import CompressedImage
from foxglove_schemas_protobuf.CubePrimitive_pb2 import CubePrimitive
from foxglove_schemas_protobuf.LinePrimitive_pb2 import LinePrimitive
from foxglove_schemas_protobuf.Log_pb2 import Log
from foxglove_schemas_protobuf.Point3_pb2 import Point3
from foxglove_schemas_protobuf.Pose_pb2 import Pose
from foxglove_schemas_protobuf.PoseInFrame_pb2 import PoseInFrame
from foxglove_schemas_protobuf.Quaternion_pb2 import Quaternion
from foxglove_schemas_protobuf.SceneEntity_pb2 import SceneEntity
from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate
from foxglove_schemas_protobuf.SpherePrimitive_pb2 import SpherePrimitive
from foxglove_schemas_protobuf.Vector3_pb2 import Vector3
from google.protobuf import descriptor_pb2, descriptor_pool, message_factory
from google.protobuf.timestamp_pb2 import Timestamp
from mcap_protobuf.writer import Writer
from PIL import Image

from selfnav.protocol.schema import REWARD_SOURCES

STEP_NS = 100_000_000
"""Simulated time per step (0.1 s)."""


def _step_class():
    """selfnav.Step: one step's action, rewards by source (one field each), goal index and whether it was reached."""
    f = descriptor_pb2.FileDescriptorProto(name="selfnav/step.proto", package="selfnav", syntax="proto3")
    m = f.message_type.add(name="Step")
    T = descriptor_pb2.FieldDescriptorProto
    fields = [("episode", T.TYPE_INT64), ("t", T.TYPE_INT64), ("action", T.TYPE_INT32), ("goal", T.TYPE_INT32),
              ("reached", T.TYPE_BOOL)] + [(f"reward_{s}", T.TYPE_DOUBLE) for s in REWARD_SOURCES]
    for k, (name, kind) in enumerate(fields, 1):
        m.field.add(name=name, number=k, type=kind, label=T.LABEL_OPTIONAL)
    pool = descriptor_pool.DescriptorPool()
    pool.Add(f)
    return message_factory.GetMessageClass(pool.FindMessageTypeByName("selfnav.Step"))


Step = _step_class()


def software_versions() -> dict[str, str]:
    out = {"python": platform.python_version()}
    for pkg in ("selfnav", "torch", "pybullet", "eclipse-zenoh", "rerun-sdk", "mcap", "gymnasium"):
        try:
            out[pkg] = version(pkg)
        except PackageNotFoundError:
            out[pkg] = "unknown"
    return out


def _ts(ns: int) -> Timestamp:
    return Timestamp(seconds=ns // 1_000_000_000, nanos=ns % 1_000_000_000)


def _png(img: np.ndarray) -> bytes:
    buf = io.BytesIO()
    Image.fromarray(np.ascontiguousarray(img)).save(buf, format="PNG")
    return buf.getvalue()


def _pose(x: float, y: float, z: float = 0.0, yaw: float = 0.0) -> Pose:
    return Pose(position=Vector3(x=x, y=y, z=z),
                orientation=Quaternion(x=0.0, y=0.0, z=math.sin(yaw / 2), w=math.cos(yaw / 2)))


def _rgba(r, g, b, a=1.0) -> Color:
    return Color(r=r / 255, g=g / 255, b=b / 255, a=a)


class EpisodeRecorder:
    """One episode (or one evaluation) as an MCAP file in Foxglove's schemas."""

    def __init__(self, path: str, geometry, config: dict | None = None, episode: int = 0):
        self.f = open(path, "wb")
        self.w = Writer(self.f)
        self.episode, self.t, self.path_xy = episode, 0, []
        spec = geometry.spec
        self.w.add_metadata("house", {"spec": spec.to_json()})
        self.w.add_metadata("config", {"config": json.dumps(config or {})})
        self.w.add_metadata("versions", software_versions())
        self._house(geometry)
        self._goal_shown = None

    def _ns(self) -> int:
        return self.t * STEP_NS

    def _house(self, geo) -> None:
        spec, z0 = geo.spec, geo.spec.floor_z(0)
        cubes = []
        for s in spec.solids:
            if not s.collides or s.hi[2] <= z0 or s.lo[2] >= z0 + spec.wall_height:
                continue
            c = [(a + b) / 2 for a, b in zip(s.lo, s.hi)]
            size = [b - a for a, b in zip(s.lo, s.hi)]
            colour = _rgba(60, 60, 60, 0.9) if s.kind == "wall" else _rgba(80, 110, 170, 0.7)
            cubes.append(CubePrimitive(pose=_pose(*c), size=Vector3(x=size[0], y=size[1], z=size[2]), color=colour))
        self.w.write_message("/scene", SceneUpdate(entities=[SceneEntity(timestamp=_ts(0), frame_id="map",
                                                                         id="house", cubes=cubes)]), 0, 0)

    def log(self, text: str, level: int = 2) -> None:
        self.w.write_message("/log", Log(timestamp=_ts(self._ns()), level=level, message=text, name="selfnav"),
                             self._ns(), self._ns())

    def step(self, obs: np.ndarray, pose, action: int | None = None, rewards=None, goal: int = -1,
             reached: bool = False, goal_view: np.ndarray | None = None, goal_xy=None, smb_xy=(), edges=()) -> None:
        """One step: the view, the pose (x, y, z, yaw), what was done and paid, and the map's state."""
        ns = self._ns()
        x, y, z, yaw = (float(v) for v in pose)
        self.path_xy.append((x, y))
        self.w.write_message("/camera", CompressedImage(timestamp=_ts(ns), frame_id="camera", data=_png(obs),
                                                        format="png"), ns, ns)
        self.w.write_message("/pose", PoseInFrame(timestamp=_ts(ns), frame_id="map", pose=_pose(x, y, z, yaw)), ns,
                             ns)
        fields = {"episode": self.episode, "t": self.t, "action": -1 if action is None else int(action),
                  "goal": int(goal), "reached": bool(reached)}
        if rewards is not None:
            fields.update({f"reward_{s}": float(v) for s, v in zip(REWARD_SOURCES, rewards)})
        self.w.write_message("/step", Step(**fields), ns, ns)
        if goal_view is not None and goal != self._goal_shown:
            self._goal_shown = goal
            self.w.write_message("/goal_image", CompressedImage(timestamp=_ts(ns), frame_id="goal",
                                                                data=_png(goal_view), format="png"), ns, ns)
            self.log(f"goal {goal} set")
        if reached:
            self.log(f"goal {goal} reached at step {self.t}")
        self._scene(ns, smb_xy, edges, goal_xy)
        self.t += 1

    def _scene(self, ns, smb_xy, edges, goal_xy) -> None:
        ent = SceneEntity(timestamp=_ts(ns), frame_id="map", id="memory")
        ent.spheres.extend(SpherePrimitive(pose=_pose(px, py, 0.3), size=Vector3(x=0.3, y=0.3, z=0.3),
                                           color=_rgba(40, 160, 80)) for px, py in smb_xy)
        if edges:
            ent.lines.append(LinePrimitive(type=LinePrimitive.LINE_LIST, thickness=0.04, color=_rgba(40, 120, 200),
                                           points=[Point3(x=p[0], y=p[1], z=0.3) for e in edges for p in e]))
        if len(self.path_xy) > 1:
            ent.lines.append(LinePrimitive(type=LinePrimitive.LINE_STRIP, thickness=0.05, color=_rgba(230, 60, 40),
                                           points=[Point3(x=px, y=py, z=0.05) for px, py in self.path_xy]))
        if goal_xy is not None:
            ent.spheres.append(SpherePrimitive(pose=_pose(goal_xy[0], goal_xy[1], 0.5),
                                               size=Vector3(x=0.5, y=0.5, z=0.5), color=_rgba(200, 40, 200)))
        self.w.write_message("/scene", SceneUpdate(entities=[ent]), ns, ns)

    def close(self) -> None:
        self.w.finish()
        self.f.close()


class FoxgloveEval:
    """An observer of evaluation.episodes.navigation_eval (`selfnav eval RUN --record DIR`): one MCAP file per
    navigation episode, DIR/eval_episode_<k>.mcap, with every step's view, pose and action, each goal's view and
    place, and the results in /log."""

    def __init__(self, folder: str, config: dict | None = None):
        self.folder, self.config, self.rec, self.files = folder, config, None, []
        os.makedirs(folder, exist_ok=True)

    def __call__(self, env, eval_set) -> "FoxgloveEval":
        self.env, self.eval_set = env, eval_set
        return self

    def episode(self, k: int, env) -> None:
        self.close()
        path = os.path.join(self.folder, f"eval_episode_{k:03d}.mcap")
        self.rec = EpisodeRecorder(path, env.geometry, self.config, episode=k)
        self.files.append(path)
        self.rec.log(f"episode {k}: exploring from the entrance")

    def step(self, t: int, obs, env, goal: int | None, action: int | None = None) -> None:
        view = xy = None
        if goal is not None:
            view, g = self.eval_set.views[goal], self.eval_set.states[goal]
            xy = (g.x, g.y)
        self.rec.step(obs, env.pose, action, goal=-1 if goal is None else goal, goal_view=view, goal_xy=xy)

    def goal_done(self, record: dict, goal_state) -> None:
        self.rec.log(f"goal {record['goal']}: {'reached' if record['success'] else 'failed'} in {record['steps']} "
                     f"steps, shortest {record['shortest_m']:.1f} m, walked {record['walked_m']:.1f} m",
                     level=2 if record["success"] else 3)

    def close(self) -> None:
        if self.rec is not None:
            self.rec.close()
            self.rec = None


class ActorRecorder:
    """`selfnav train --record DIR`: the first actor writes the first episode of each stage and every `every`-th
    of its episodes (by episode number) as DIR/<actor>_episode_<k>.mcap, from the chunks it sends (views, poses, actions, rewards by source, goals) and
    its map at each chunk's end (SMB entries, graph edges, the goal's place)."""

    def __init__(self, folder: str, config: dict | None = None, every: int = 10):
        os.makedirs(folder, exist_ok=True)
        self.folder, self.config, self.every = folder, config, max(1, every)
        self.open: dict[int, EpisodeRecorder] = {}
        self.files: list[str] = []
        self.stages_seen: set[str] = set()

    def __call__(self, core, msgs) -> None:
        for m in msgs:
            if m.type != "traj":
                continue
            ep, stage = m.meta["episode"], m.meta["stage"]
            if ep not in self.open:
                first = stage not in self.stages_seen and m.meta["chunk"] == 0
                if not (first or (ep % self.every == 0 and m.meta["chunk"] == 0)):
                    continue
                self.stages_seen.add(stage)
            slot = next((i for i, s in enumerate(core.slots) if s.episode == ep), None)
            if slot is None:
                continue
            view = core.map_view(slot)
            rec = self.open.get(ep)
            if rec is None:
                path = os.path.join(self.folder, f"{core.id}_episode_{ep:05d}.mcap")
                rec = self.open[ep] = EpisodeRecorder(path, view.geometry, self.config, episode=ep)
                self.files.append(path)
                rec.log(f"{core.id} episode {ep}, stage {m.meta['stage']}")
            a = m.arrays
            for k in range(len(a["actions"])):
                goal = int(a["goal_id"][k]) if "goal_id" in a else -1
                rec.step(a["obs"][k], a["pose"][k], int(a["actions"][k]), a["rewards"][k], goal=goal,
                         reached=bool(a["dones"][k]), goal_view=view.goal_view if goal >= 0 else None,
                         goal_xy=view.goal_xy if goal >= 0 else None, smb_xy=view.smb_xy, edges=view.edges)
            if m.meta["last"]:
                self.open.pop(ep).close()

    def close(self) -> None:
        for rec in self.open.values():
            rec.close()
        self.open = {}
