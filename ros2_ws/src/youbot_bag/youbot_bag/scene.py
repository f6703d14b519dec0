"""The robot, the cube and the lift in every bag: descriptions, /tf_static, /tf and markers, written at close.

While recording, the recorder only keeps the raw CDR payloads of the topics in :data:`SCENE_INPUTS`
(a list append per message: nothing is decoded on the graph's time). When it closes, :func:`write_scene` decodes
them and adds to the same bag, before its summary and ``metadata.yaml`` are written:

- ``/robot_description``, ``/lift/robot_description`` (std_msgs/String): the shipped URDFs;
- ``/tf_static``: every fixed joint of both URDFs, ``world -> odom`` (the identity: the odometry starts at
  the true initial pose) and ``odom -> lift_base``, one TFMessage;
- ``/tf``: per state tick one TFMessage with ``odom -> base_footprint`` from the odometry's estimate
  (``/odom``, as REP-105 has it), the truth under its own frame ``world -> base_footprint_truth``
  (``/ground_truth/odom``), every moving joint of the youBot (``/joint_states``) and ``odom -> cube``
  (``/cube/pose``); per lift scan one with the lift's joints (``/lift/joint_states``). A bag without
  ``/odom`` (none recorded) has the truth on ``odom -> base_footprint``, as bags before issue 32 had;
- ``/scene/markers`` (visualization_msgs/MarkerArray): the cube (locked to its frame), its start
  and goal (the task's T_sc,final), the lift's workpiece.

A run in a workcell (its ``/task/config`` has ``cell.enabled``) has its lift where the cell puts it:
``odom -> lift_base`` at ``cell.lift_xy`` and ``/lift/robot_description`` the lift with the cell's
platform (:func:`youbot_description.scene.lift_station`, :func:`~youbot_description.scene.lift_urdf_text`);
its markers show the lift zone (a translucent disc of ``cell.zone_radius_m`` on the floor) and no
workpiece, which a cell does not have.

The latched topics are logged at the bag's start and offered transient-local (depth 1), as
robot_state_publisher offers them; ``/tf`` is logged at the log time of the state it comes from,
stamped with that state's header stamp. The transforms are robot_state_publisher's
(:mod:`youbot_description.urdf`). The inputs are read field by field (:func:`joint_state_fields`,
:func:`pose_fields`) and TFMessage is packed directly (:class:`TFPacker`), both tested equal to
rosbags' (de)serializer: building a rosbags message object per transform made the close slow
(what the close costs now is benchmark B9).

A SIGKILLed recorder writes no scene; ``youbot-bag-recover`` adds it to the rebuilt bag.
"""

from __future__ import annotations

import functools
import json
import struct
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from lift_hydraulics.lift_params import LiftParams
from youbot_bag import legacy
from youbot_cell.config import CellConfig, CellSimConfig
from youbot_core.declared_params import fields_of, from_mapping, to_mapping
from youbot_core.se3 import rotation_to_quaternion
from youbot_core.stamps import ns_to_stamp, stamp_to_ns
from youbot_core.task import CUBE_SIZE
from youbot_description import scene as description
from youbot_description.generate import lift_drawing
from youbot_description.urdf import Robot, joint_transform
from youbot_ros import topics

JOINT_STATES, GROUND_TRUTH, ODOM, CUBE_POSE, LIFT_JOINT_STATES, TASK_CONFIG, LIFT_CONFIG = (
    topics.spec(name).path for name in (topics.JOINT_STATES, topics.GROUND_TRUTH, topics.ODOM, topics.CUBE_POSE,
                                        topics.LIFT_JOINT_STATES, topics.TASK_CONFIG, topics.LIFT_CONFIG))
#: What the recorder keeps (raw) for the scene (/lift/config: what it writes itself at the start).
SCENE_INPUTS = (JOINT_STATES, GROUND_TRUTH, ODOM, CUBE_POSE, LIFT_JOINT_STATES, TASK_CONFIG, LIFT_CONFIG)
ROBOT_DESCRIPTION, LIFT_DESCRIPTION, TF, TF_STATIC, MARKERS = (
    topics.spec(name).path for name in (topics.ROBOT_DESCRIPTION, topics.LIFT_DESCRIPTION, topics.TF,
                                        topics.TF_STATIC, topics.SCENE_MARKERS))
#: Every topic the scene writes at close (computed from the others: a recovery computes them afresh).
SCENE_PATHS = (ROBOT_DESCRIPTION, LIFT_DESCRIPTION, TF, TF_STATIC, MARKERS)
#: robot_state_publisher's /tf depth (tf2's dynamic broadcaster QoS: reliable, volatile).
TF_DEPTH = 100
#: The lift zone's marker: a disc this thick (m) lying on the floor (the zone itself has no top).
ZONE_MARKER_THICKNESS = 0.01

Raw = tuple[int, bytes]  #: (log time ns, CDR payload)


@dataclass
class SceneInputs:
    """The raw payloads the scene is computed from, per topic, in arrival order."""

    messages: dict[str, list[Raw]] = field(default_factory=lambda: {t: [] for t in SCENE_INPUTS})

    def add(self, topic: str, log_ns: int, raw: bytes) -> None:
        self.messages[topic].append((log_ns, raw))

    @classmethod
    def of(cls, items: Iterable[tuple[str, int, bytes]]) -> SceneInputs:
        """From (topic, log time, raw) of a whole bag; other topics are ignored."""
        inputs = cls()
        for topic, log_ns, raw in items:
            if topic in inputs.messages:
                inputs.add(topic, log_ns, raw)
        return inputs


# --- TFMessage CDR --------------------------------------------------------------------------------

def _string_parts(text: str, offset: int) -> tuple[str, list, int]:
    """struct format, values and the new offset of a CDR string at body ``offset`` (4-aligned)."""
    data = text.encode() + b"\x00"
    pad = -offset % 4
    return f"{pad}xI{len(data)}s", [len(data), data], offset + pad + 4 + len(data)


class TFPacker:
    """CDR (little endian) of a tf2_msgs/TFMessage whose transforms join fixed (parent, child) frames.

    Layout: encapsulation header, uint32 count, then per TransformStamped: int32 sec, uint32
    nanosec, frame_id, child_frame_id (uint32 length with the NUL, bytes), padding to 8, three
    translation and four rotation float64s. Alignment counts from after the 4-byte header.
    """

    def __init__(self, frames: Sequence[tuple[str, str]]) -> None:
        self.frames = tuple(frames)
        fmt, offset = ["<4sI"], 4
        self._constants: list[list] = []
        for parent, child in self.frames:
            pad = -offset % 4
            fmt.append(f"{pad}xiI")
            offset += pad + 8
            f1, v1, offset = _string_parts(parent, offset)
            f2, v2, offset = _string_parts(child, offset)
            pad = -offset % 8
            fmt.append(f"{f1}{f2}{pad}x7d")
            offset += pad + 56
            self._constants.append(v1 + v2)
        self._struct = struct.Struct("".join(fmt))

    def pack(self, stamp_ns: int, poses: NDArray[np.float64]) -> bytes:
        """One message, every transform stamped ``stamp_ns``; ``poses`` (m, 7) rows x y z qx qy qz qw."""
        sec, nanosec = ns_to_stamp(stamp_ns)
        values: list = [b"\x00\x01\x00\x00", len(self.frames)]
        for constants, pose in zip(self._constants, poses.tolist()):
            values += [sec, nanosec, *constants, *pose]
        return self._struct.pack(*values)


@functools.lru_cache(maxsize=64)
def _packer(frames: tuple[tuple[str, str], ...]) -> TFPacker:
    """One packer per layout (building one compiles its struct): a run has a few, the live scene many calls."""
    return TFPacker(frames)


# --- reading the inputs ---------------------------------------------------------------------------

class _Cdr:
    """A reader of the few CDR fields the scene needs (rosbags' deserializer is the test oracle).

    Alignment counts from after the 4-byte encapsulation header; byte 1 of it says the byte order.
    """

    def __init__(self, raw: bytes) -> None:
        self.raw, self.pos = raw, 4
        self.end = "<" if raw[1] == 1 else ">"

    def _align(self, n: int) -> None:
        self.pos += -(self.pos - 4) % n

    def uint32(self) -> int:
        self._align(4)
        (value,) = struct.unpack_from(self.end + "I", self.raw, self.pos)
        self.pos += 4
        return value

    def stamp_ns(self) -> int:
        self._align(4)
        sec, nanosec = struct.unpack_from(self.end + "iI", self.raw, self.pos)
        self.pos += 8
        return stamp_to_ns(sec, nanosec)

    def string(self) -> str:
        n = self.uint32()
        text = self.raw[self.pos:self.pos + n - 1].decode()
        self.pos += n
        return text

    def doubles(self, n: int) -> tuple[float, ...]:
        self._align(8)
        values = struct.unpack_from(f"{self.end}{n}d", self.raw, self.pos)
        self.pos += 8 * n
        return values


def joint_state_fields(raw: bytes, previous: list | None = None) -> tuple[int, tuple[str, ...], tuple[float, ...]]:
    """(header stamp ns, names, positions) of a sensor_msgs/JointState payload.

    ``previous`` ([offset, names block bytes, names], updated here) skips decoding the names when
    the block starts at the same offset with the same bytes as in the message before: the block
    is self-delimiting, so equal bytes there mean equal names.
    """
    r = _Cdr(raw)
    stamp = r.stamp_ns()
    r.string()  # frame_id
    start = r.pos
    if previous and previous[0] == start and raw[start:start + len(previous[1])] == previous[1]:
        names = previous[2]
        r.pos += len(previous[1])
    else:
        names = tuple(r.string() for _ in range(r.uint32()))
        if previous is not None:
            previous[:] = [start, raw[start:r.pos], names]
    return stamp, names, r.doubles(r.uint32())


def pose_fields(raw: bytes, *, odometry: bool) -> tuple[int, str, str, tuple[float, ...]]:
    """(stamp ns, frame_id, child_frame_id or '', x y z qx qy qz qw) of nav_msgs/Odometry or geometry_msgs/PoseStamped."""
    r = _Cdr(raw)
    stamp = r.stamp_ns()
    frame = r.string()
    child = r.string() if odometry else ""
    return stamp, frame, child, r.doubles(7)


class _Track:
    """Poses of one (parent, child) transform over a run: stamps (n,) and rows x y z qx qy qz qw (n, 7)."""

    def __init__(self, frames: tuple[str, str], stamps, poses, log_ns) -> None:
        self.frames = frames
        self.stamps = np.asarray(stamps, dtype=np.int64)
        self.poses = np.asarray(poses, dtype=float).reshape(-1, 7)
        self.log_ns = np.asarray(log_ns, dtype=np.int64)


def _joint_tracks(robot: Robot, raws: list[Raw]) -> list[_Track]:
    """robot_state_publisher on a run's JointStates: one track per moving joint given (or mimicked)."""
    if not raws:
        return []
    previous: list = []
    fields = [joint_state_fields(raw, previous) for _, raw in raws]
    logs = np.array([log for log, _ in raws], dtype=np.int64)
    stamps = np.array([stamp or log for (stamp, _, _), log in zip(fields, logs)], dtype=np.int64)  # 0: log time
    known = {j.name for j in robot.moving_joints} | {legacy.GRIPPER_JOINT}  # an old bag's gripper: its fingers
    positions: dict[str, np.ndarray] = {}
    for i, (_, names, values) in enumerate(fields):
        for name, value in zip(names, values):
            if name in known:
                if name not in positions:
                    positions[name] = np.full(len(fields), np.nan)
                positions[name][i] = value
    tracks = []
    for name, values in robot.with_mimics(legacy.with_fingers(positions)).items():
        joint = robot.joint(name)
        given = ~np.isnan(values)
        xyz, quat = joint_transform(joint, values[given])
        tracks.append(_Track((joint.parent, joint.child), stamps[given], np.column_stack([xyz, quat]), logs[given]))
    return tracks


def _pose_track(raws: list[Raw], *, odometry: bool, child: str | None = None,
                frames: tuple[str, str] | None = None) -> list[_Track]:
    """One track of poses; its frames are the first message's (``child`` replaces its child), or ``frames``."""
    if not raws:
        return []
    fields = [pose_fields(raw, odometry=odometry) for _, raw in raws]
    logs = [log for log, _ in raws]
    _, frame, own_child, _ = fields[0]
    return [_Track(frames or (frame, child or own_child), [s or log for (s, *_), log in zip(fields, logs)],
                   [pose for *_, pose in fields], logs)]


def _tf_messages(tracks: list[_Track]) -> list[Raw]:
    """One TFMessage per stamp holding every track's transform at that stamp, logged at the earliest source."""
    if not tracks:
        return []
    stamps = np.unique(np.concatenate([t.stamps for t in tracks]))
    n, m = len(stamps), len(tracks)
    poses = np.full((n, m, 7), np.nan)
    log_ns = np.full(n, np.iinfo(np.int64).max, dtype=np.int64)
    for j, track in enumerate(tracks):
        index = np.searchsorted(stamps, track.stamps)
        poses[index, j] = track.poses
        np.minimum.at(log_ns, index, track.log_ns)
    present = ~np.isnan(poses[:, :, 0])
    if present.all():  # the usual case: every transform at every stamp, one layout
        packer = _packer(tuple(t.frames for t in tracks))
        return [(int(log), packer.pack(int(stamp), rows)) for log, stamp, rows in zip(log_ns, stamps, poses)]
    packers: dict[bytes, tuple[TFPacker, np.ndarray]] = {}
    out = []
    for i in range(n):
        key = present[i].tobytes()
        if key not in packers:
            columns = np.nonzero(present[i])[0]
            packers[key] = (_packer(tuple(tracks[j].frames for j in columns)), columns)
        packer, columns = packers[key]
        out.append((int(log_ns[i]), packer.pack(int(stamps[i]), poses[i, columns])))
    return out


# --- the scene ------------------------------------------------------------------------------------

@dataclass
class SceneTopic:
    """One topic the scene adds and its (log time, CDR) messages; type and QoS are the registry's."""

    topic: str
    messages: list[Raw]

    @property
    def msgtype(self) -> str:
        return topics.spec(self.topic).msgtype


def _string_cdr(typestore, text: str) -> bytes:
    return bytes(typestore.serialize_cdr(typestore.types["std_msgs/msg/String"](data=text), "std_msgs/msg/String"))


def _markers(typestore, stamp_ns: int, cube_start: list[float] | None, cube_goal: list[float] | None,
             workpiece: Sequence[float] | None, zone: tuple[float, float, float] | None) -> bytes:
    """MarkerArray: the cube in its frame, translucent start and goal in odom, the workpiece (its size, m)
    on the platform, the lift zone (x, y, radius, m) on the floor."""
    t = typestore.types
    Marker = t["visualization_msgs/msg/Marker"]
    sec, nanosec = ns_to_stamp(stamp_ns)

    def marker(ns: str, frame: str, pose: Sequence[float], size: Sequence[float], rgba: Sequence[float],
               locked: bool, kind: int = Marker.CUBE) -> object:
        return Marker(
            header=t["std_msgs/msg/Header"](stamp=t["builtin_interfaces/msg/Time"](sec=sec, nanosec=nanosec),
                                            frame_id=frame),
            ns=ns, id=0, type=kind, action=Marker.ADD,
            pose=t["geometry_msgs/msg/Pose"](position=t["geometry_msgs/msg/Point"](x=pose[0], y=pose[1], z=pose[2]),
                                             orientation=t["geometry_msgs/msg/Quaternion"](
                                                 x=pose[3], y=pose[4], z=pose[5], w=pose[6])),
            scale=t["geometry_msgs/msg/Vector3"](x=size[0], y=size[1], z=size[2]),
            color=t["std_msgs/msg/ColorRGBA"](r=rgba[0], g=rgba[1], b=rgba[2], a=rgba[3]),
            lifetime=t["builtin_interfaces/msg/Duration"](sec=0, nanosec=0), frame_locked=locked,
            points=[], colors=[], texture_resource="",
            texture=t["sensor_msgs/msg/CompressedImage"](
                header=t["std_msgs/msg/Header"](stamp=t["builtin_interfaces/msg/Time"](sec=0, nanosec=0), frame_id=""),
                format="", data=np.zeros(0, dtype=np.uint8)),
            uv_coordinates=[], text="", mesh_resource="",
            mesh_file=t["visualization_msgs/msg/MeshFile"](filename="", data=np.zeros(0, dtype=np.uint8)),
            mesh_use_embedded_materials=False)

    cube = (CUBE_SIZE,) * 3
    markers = [marker("cube", description.CUBE_FRAME, (0, 0, 0, 0, 0, 0, 1), cube, (0.95, 0.75, 0.1, 1.0), True)]
    if cube_start is not None:
        markers.append(marker("cube_start", topics.ODOM_FRAME, cube_start, cube, (0.95, 0.75, 0.1, 0.25), False))
    if cube_goal is not None:
        markers.append(marker("cube_goal", topics.ODOM_FRAME, cube_goal, cube, (0.1, 0.8, 0.2, 0.35), False))
    if workpiece is not None:
        markers.append(marker("workpiece", "lift_platform", (0, 0, workpiece[2] / 2, 0, 0, 0, 1),
                              workpiece, (0.35, 0.35, 0.38, 1.0), True))
    if zone is not None:
        x, y, radius = zone
        markers.append(marker("lift_zone", topics.ODOM_FRAME, (x, y, ZONE_MARKER_THICKNESS / 2, 0, 0, 0, 1),
                              (2 * radius, 2 * radius, ZONE_MARKER_THICKNESS), (0.85, 0.15, 0.1, 0.2), False,
                              Marker.CYLINDER))
    msg = t["visualization_msgs/msg/MarkerArray"](markers=markers)
    return bytes(typestore.serialize_cdr(msg, "visualization_msgs/msg/MarkerArray"))


def _json_message(typestore, raws: list[Raw]) -> dict | None:
    """The JSON object of the last std_msgs/String of ``raws`` (None: none, or not a JSON object)."""
    if not raws:
        return None
    try:
        doc = json.loads(typestore.deserialize_cdr(raws[-1][1], "std_msgs/msg/String").data)
    except (ValueError, KeyError, TypeError, AttributeError):
        return None
    return doc if isinstance(doc, dict) else None


def _run_config(typestore, raws: list[Raw]) -> CellSimConfig | None:
    """The run's configuration from its last /task/config (the plant's flat parameters), or None if it
    has none or it does not read as one."""
    doc = _json_message(typestore, raws)
    try:
        return None if doc is None else CellSimConfig.from_flat(doc)
    except (ValueError, KeyError, TypeError, AttributeError):  # ConfigError is a ValueError
        return None


def lift_config_cdr(typestore, params: LiftParams) -> bytes:
    """The /lift/config message of a run: the lift's parameters as JSON, by their names in the lift_node section."""
    return _string_cdr(typestore, json.dumps(to_mapping(params), sort_keys=True))


def _lift_params(typestore, raws: list[Raw]) -> LiftParams | None:
    """The lift's parameters from the last /lift/config; see :func:`lift_params_from`."""
    return lift_params_from(_json_message(typestore, raws))


def lift_params_from(doc: dict | None) -> LiftParams | None:
    """The lift's parameters of a /lift/config JSON object (names this LiftParams does not have are left out);
    None without one, or when it does not read as LiftParams (then the lift is drawn from the defaults).

    >>> lift_params_from({"stroke_m": 0.42, "from_a_newer_lift": 1}).stroke_m, lift_params_from({"stroke_m": "x"})
    (0.42, None)
    """
    if not isinstance(doc, dict):
        return None
    try:
        return from_mapping(LiftParams, {k: v for k, v in doc.items() if k in fields_of(LiftParams)})
    except (ValueError, TypeError):  # ConfigError is a ValueError
        return None


def _cube_goal(cfg: CellSimConfig | None) -> list[float] | None:
    """The goal pose (x y z qx qy qz qw), the task's T_sc,final (in a cell the plant's task has it on the platform)."""
    if cfg is None:
        return None
    goal = cfg.task.tsc_final()
    return [*goal[:3, 3].tolist(), *rotation_to_quaternion(goal[:3, :3]).tolist()]


@dataclass(frozen=True)
class SceneSetup:
    """What the scene is drawn from besides the states: the run's config (/task/config) and the lift's
    parameters (/lift/config), as far as the bag has them, and the two robots drawn from them."""

    cfg: CellSimConfig | None
    lift_params: LiftParams | None

    @classmethod
    def of(cls, inputs: SceneInputs, typestore) -> SceneSetup:
        msgs = inputs.messages
        return cls(_run_config(typestore, msgs[TASK_CONFIG]), _lift_params(typestore, msgs[LIFT_CONFIG]))

    @property
    def cell(self) -> CellConfig | None:
        return self.cfg.cell if self.cfg is not None and self.cfg.cell.enabled else None

    @property
    def youbot(self) -> Robot:
        return description.robot("youbot")

    @functools.cached_property
    def lift(self) -> Robot:
        return description.lift_robot(self.cell, self.lift_params)


#: What /tf is made of: per input topic, its transforms. The robot's (the chassis from the true pose, the
#: joints, the cube) go out together, one TFMessage per state tick; the lift's one per lift state.
ROBOT_TF_SOURCES = (ODOM, GROUND_TRUTH, JOINT_STATES, CUBE_POSE)
#: REP-105: the odometry's estimate on odom -> base_footprint, the truth under its own frame.
ESTIMATE_FRAMES = (topics.ODOM_FRAME, topics.BASE_FRAME)
TRUTH_FRAMES = (topics.WORLD_FRAME, topics.TRUTH_FRAME)
LIFT_TF_SOURCES = (LIFT_JOINT_STATES,)


def tf_tracks(setup: SceneSetup, topic: str, raws: list[Raw], *, has_odom: bool = True) -> list[_Track]:
    """The transforms of ``raws``, messages of one of the /tf sources above. ``has_odom``: whether the run has
    /odom; without it (bags before issue 32) the truth takes odom -> base_footprint, whatever frames it names."""
    if topic == ODOM:
        return _pose_track(raws, odometry=True, frames=ESTIMATE_FRAMES)
    if topic == GROUND_TRUTH:
        return _pose_track(raws, odometry=True, frames=TRUTH_FRAMES if has_odom else ESTIMATE_FRAMES)
    if topic == CUBE_POSE:
        return _pose_track(raws, odometry=False, child=description.CUBE_FRAME)
    if topic == JOINT_STATES:
        return _joint_tracks(setup.youbot, raws)
    if topic == LIFT_JOINT_STATES:
        return _joint_tracks(setup.lift, raws)
    raise KeyError(f"{topic} is not a source of /tf")


def latched_topics(setup: SceneSetup, typestore, start_ns: int, cube_start: list[float] | None,
                   has_lift: bool) -> list[SceneTopic]:
    """The scene's latched topics, logged and stamped ``start_ns``: the descriptions, /tf_static (every fixed
    joint, and the lift's station when the lift ran) and the markers (the cube's start pose ``cube_start``)."""
    youbot, cell = setup.youbot, setup.cell
    static = [(j.parent, j.child, [*j.xyz, *j.origin_quaternion]) for j in youbot.fixed_joints]
    static += [(topics.WORLD_FRAME, topics.ODOM_FRAME, [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0])]
    x, y, _ = description.lift_station(cell)
    if has_lift:
        static += [(topics.ODOM_FRAME, description.LIFT_ROOT, [x, y, 0.0, *description.lift_station_quaternion(cell)])]
        static += [(j.parent, j.child, [*j.xyz, *j.origin_quaternion]) for j in setup.lift.fixed_joints]
    static_raw = _packer(tuple((p, c) for p, c, _ in static)).pack(start_ns, np.array([pose for *_, pose in static]))
    drawing = lift_drawing(cell, setup.lift_params)
    out = [
        SceneTopic(ROBOT_DESCRIPTION, [(start_ns, _string_cdr(typestore, description.urdf_text("youbot")))]),
        SceneTopic(TF_STATIC, [(start_ns, static_raw)]),
        SceneTopic(MARKERS, [(start_ns, _markers(typestore, start_ns, cube_start, _cube_goal(setup.cfg),
                                                 drawing.workpiece_size if has_lift else None,
                                                 (x, y, cell.zone_radius_m) if cell is not None else None))]),
    ]
    if has_lift:
        lift_urdf = _string_cdr(typestore, description.lift_urdf_text(cell, setup.lift_params))
        out.insert(1, SceneTopic(LIFT_DESCRIPTION, [(start_ns, lift_urdf)]))
    return out


def tf_messages(setup: SceneSetup, msgs: dict[str, list[Raw]], *, has_odom: bool | None = None) -> list[Raw]:
    """/tf of the source messages ``msgs`` (by topic), in log-time order: one TFMessage per stamp of the robot's
    sources and one per lift state. ``has_odom`` (default: whether ``msgs`` has /odom): see :func:`tf_tracks`."""
    odom = bool(msgs.get(ODOM)) if has_odom is None else has_odom
    robot = [track for topic in ROBOT_TF_SOURCES
             for track in tf_tracks(setup, topic, msgs.get(topic, []), has_odom=odom)]
    lift = [track for topic in LIFT_TF_SOURCES for track in tf_tracks(setup, topic, msgs.get(topic, []))]
    return sorted(_tf_messages(robot) + _tf_messages(lift), key=lambda m: m[0])


def scene_topics(inputs: SceneInputs, typestore) -> list[SceneTopic]:
    """The scene of a run, or nothing if no joint state was recorded (then there is no robot to show)."""
    msgs = inputs.messages
    if not msgs[JOINT_STATES]:
        return []
    setup = SceneSetup.of(inputs, typestore)
    start = min(log for items in msgs.values() for log, _ in items[:1])
    tf = tf_messages(setup, msgs)
    cube = msgs[CUBE_POSE]
    out = latched_topics(setup, typestore, start, list(pose_fields(cube[0][1], odometry=False)[3]) if cube else None,
                         bool(msgs[LIFT_JOINT_STATES]))
    out.insert(len(out) - 1, SceneTopic(TF, tf))
    return out


class LiveScene:
    """The scene as the run goes, from the same pieces as :func:`scene_topics`: :meth:`feed` it the run's
    messages, a batch at a time, and it gives the scene's messages that follow from them.

    The latched topics come once there is a joint state, and again whenever what they are drawn from
    changes (the run's config, the lift's parameters, the cube's start, the lift's first state); /tf comes
    per batch (``tf``: only when someone wants it, a viewer subscribed), as the bag has it: one TFMessage
    per stamp of the robot's sources, one per lift state (a tick whose sources fall into two batches
    comes in two). The transforms are computed for a whole batch at once: per message, the vectorised
    kinematics cost milliseconds (numpy's per-call overhead), which the live view cannot spend per tick.
    """

    def __init__(self, typestore) -> None:
        self.typestore = typestore
        self.inputs = SceneInputs()  #: only the configs: the latest /task/config and /lift/config
        self.setup = SceneSetup(None, None)
        self.start_ns: int | None = None
        self.cube_start: list[float] | None = None
        self.has_lift = False
        self.states = False
        self.has_odom = False
        self.sent: dict[str, bytes] = {}

    def feed(self, batch: Sequence[tuple[str, int, bytes]], *, tf: bool = True) -> list[tuple[str, int, bytes]]:
        """The scene's (topic, log time, CDR) messages that ``batch`` ((topic, log time, CDR) of the run) brings."""
        changed = False
        sources: dict[str, list[Raw]] = {}
        for topic, log_ns, raw in batch:
            if topic not in _LIVE_INPUTS:
                continue
            self.start_ns = log_ns if self.start_ns is None else min(self.start_ns, log_ns)
            if topic in (TASK_CONFIG, LIFT_CONFIG):
                self.inputs.messages[topic][:] = [(log_ns, raw)]
                self.setup = SceneSetup.of(self.inputs, self.typestore)
                changed = True
            elif topic == CUBE_POSE and self.cube_start is None:
                self.cube_start, changed = list(pose_fields(raw, odometry=False)[3]), True
            elif topic == LIFT_JOINT_STATES and not self.has_lift:
                self.has_lift = changed = True
            elif topic == JOINT_STATES and not self.states:
                self.states = changed = True
            self.has_odom = self.has_odom or topic == ODOM
            if topic in _TF_SOURCES:
                sources.setdefault(topic, []).append((log_ns, raw))
        out = self._latched() if changed and self.states else []
        if tf and self.states and sources:
            out += [(TF, log, msg) for log, msg in tf_messages(self.setup, sources, has_odom=self.has_odom)]
        return out

    def _latched(self) -> list[tuple[str, int, bytes]]:
        """The latched topics whose message differs from the one last given."""
        out = []
        for item in latched_topics(self.setup, self.typestore, self.start_ns, self.cube_start, self.has_lift):
            ((log, raw),) = item.messages
            if self.sent.get(item.topic) != raw:
                self.sent[item.topic] = raw
                out.append((item.topic, log, raw))
        return out


_TF_SOURCES = (*ROBOT_TF_SOURCES, *LIFT_TF_SOURCES)
_LIVE_INPUTS = frozenset((*_TF_SOURCES, TASK_CONFIG, LIFT_CONFIG))


def offered_qos(topic: str) -> list:
    """What robot_state_publisher offers on a scene topic, the registry's profile: reliable, transient-local
    depth 1 (latched) or volatile depth 100 (/tf)."""
    from youbot_bag.bag_qos import graph_profile, to_bag_qos

    return [to_bag_qos(graph_profile(topic))]


def write_scene(writer, inputs: SceneInputs, typestore) -> dict[str, int]:
    """Add the scene to an open rosbags Writer; returns messages written per topic."""
    counts = {}
    for item in scene_topics(inputs, typestore):
        conn = writer.add_connection(item.topic, item.msgtype, typestore=typestore,
                                     offered_qos_profiles=offered_qos(item.topic))
        for log_ns, raw in item.messages:
            writer.write(conn, log_ns, raw)
        counts[item.topic] = len(item.messages)
    return counts
