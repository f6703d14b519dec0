"""The robot, the cube and the lift in every bag: descriptions, /tf_static, /tf and markers, written at close.

While recording, the recorder only keeps the raw CDR payloads of four topics (a list append per
message: nothing is decoded on the graph's time). When it closes, :func:`write_scene` decodes
them and adds to the same bag, before its summary and ``metadata.yaml`` are written:

- ``/robot_description``, ``/lift/robot_description`` (std_msgs/String): the shipped URDFs;
- ``/tf_static``: every fixed joint of both URDFs and ``odom -> lift_base``, one TFMessage;
- ``/tf``: per state tick one TFMessage with ``odom -> base_footprint`` (``/ground_truth/odom``),
  every moving joint of the youBot (``/joint_states``, mimic fingers included) and
  ``odom -> cube`` (``/cube/pose``); per lift scan one with the lift's joints (``/lift/joint_states``);
- ``/scene/markers`` (visualization_msgs/MarkerArray): the cube (locked to its frame), its start
  and goal, the lift's workpiece.

The latched topics are logged at the bag's start and offered transient-local (depth 1), as
robot_state_publisher offers them; ``/tf`` is logged at the log time of the state it comes from,
stamped with that state's header stamp. The transforms are robot_state_publisher's
(:mod:`youbot_description.urdf`). TFMessage is packed directly (:class:`TFPacker`, equal byte
for byte to rosbags' serializer, tested): building rosbags message objects took 0.5 ms per
message, the packer about 10 us.

A SIGKILLed recorder writes no scene; ``youbot-bag-recover`` adds it to the rebuilt bag.
"""

from __future__ import annotations

import json
import struct
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from youbot_core.task import CUBE_SIZE
from youbot_description import scene as description
from youbot_description.generate import WORKPIECE_SIZE
from youbot_description.urdf import Robot, joint_transform
from youbot_ros import topics

JOINT_STATES, GROUND_TRUTH, CUBE_POSE, LIFT_JOINT_STATES, TASK_CONFIG = (
    topics.spec(name).path for name in (topics.JOINT_STATES, topics.GROUND_TRUTH, topics.CUBE_POSE,
                                        topics.LIFT_JOINT_STATES, topics.TASK_CONFIG))
#: What the recorder keeps (raw) for the scene.
SCENE_INPUTS = (JOINT_STATES, GROUND_TRUTH, CUBE_POSE, LIFT_JOINT_STATES, TASK_CONFIG)
ROBOT_DESCRIPTION, LIFT_DESCRIPTION, TF, TF_STATIC, MARKERS = (
    topics.spec(name).path for name in (topics.ROBOT_DESCRIPTION, topics.LIFT_DESCRIPTION, topics.TF,
                                        topics.TF_STATIC, topics.SCENE_MARKERS))
TF_TYPE = "tf2_msgs/msg/TFMessage"
#: robot_state_publisher's /tf depth (tf2's dynamic broadcaster QoS).
TF_DEPTH = 100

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
        sec, nanosec = divmod(int(stamp_ns), 1_000_000_000)
        values: list = [b"\x00\x01\x00\x00", len(self.frames)]
        for constants, pose in zip(self._constants, poses.tolist()):
            values += [sec, nanosec, *constants, *pose]
        return self._struct.pack(*values)


# --- decoding the inputs --------------------------------------------------------------------------

def _pose7(p) -> list[float]:
    return [p.position.x, p.position.y, p.position.z, p.orientation.x, p.orientation.y, p.orientation.z,
            p.orientation.w]


def _stamp(msg) -> int:
    return int(msg.header.stamp.sec) * 1_000_000_000 + int(msg.header.stamp.nanosec)


@dataclass
class _Frames:
    """Transforms of one robot over a run: per stamp, (parent, child) -> pose (x y z qx qy qz qw)."""

    by_stamp: dict[int, dict[tuple[str, str], list[float]]] = field(default_factory=dict)
    log_ns: dict[int, int] = field(default_factory=dict)

    def put(self, stamp: int, log_ns: int, frames: tuple[str, str], pose: Sequence[float]) -> None:
        self.by_stamp.setdefault(stamp, {})[frames] = list(pose)
        self.log_ns[stamp] = min(log_ns, self.log_ns.get(stamp, log_ns))


def _joint_frames(robot: Robot, decoded: list[tuple[int, object]], out: _Frames) -> None:
    """robot_state_publisher on a list of (log time, JointState): every moving joint that is given (or mimicked)."""
    if not decoded:
        return
    stamps = [_stamp(m) or log for log, m in decoded]  # a zero stamp takes the log time, as the recipe says
    names = sorted({n for _, m in decoded for n in m.name})
    known = {j.name for j in robot.moving_joints}
    positions = {}
    for name in names:
        if name in known:
            positions[name] = np.array([m.position[list(m.name).index(name)] if name in m.name else np.nan
                                        for _, m in decoded], dtype=float)
    for joint_name, values in robot.with_mimics(positions).items():
        joint = robot.joint(joint_name)
        xyz, quat = joint_transform(joint, np.nan_to_num(values))
        poses = np.column_stack([xyz, quat]).tolist()
        for i, (log, _) in enumerate(decoded):
            if not np.isnan(values[i]):
                out.put(stamps[i], log, (joint.parent, joint.child), poses[i])


def _decode(typestore, raws: list[Raw], msgtype: str) -> list[tuple[int, object]]:
    return [(log, typestore.deserialize_cdr(raw, msgtype)) for log, raw in raws]


# --- the scene ------------------------------------------------------------------------------------

@dataclass
class SceneTopic:
    """One topic the scene adds: its type, whether it is latched, and its (log time, CDR) messages."""

    topic: str
    msgtype: str
    latched: bool
    messages: list[Raw]


def _string_cdr(typestore, text: str) -> bytes:
    return bytes(typestore.serialize_cdr(typestore.types["std_msgs/msg/String"](data=text), "std_msgs/msg/String"))


def _markers(typestore, stamp_ns: int, cube_start: list[float] | None, cube_goal: list[float] | None,
             lift: bool) -> bytes:
    """MarkerArray: the cube in its frame, translucent start and goal in odom, the workpiece on the platform."""
    t = typestore.types
    Marker = t["visualization_msgs/msg/Marker"]
    sec, nanosec = divmod(stamp_ns, 1_000_000_000)

    def marker(ns: str, frame: str, pose: Sequence[float], size: Sequence[float], rgba: Sequence[float],
               locked: bool) -> object:
        return Marker(
            header=t["std_msgs/msg/Header"](stamp=t["builtin_interfaces/msg/Time"](sec=sec, nanosec=nanosec),
                                            frame_id=frame),
            ns=ns, id=0, type=Marker.CUBE, action=Marker.ADD,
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
    if lift:
        markers.append(marker("workpiece", "lift_platform", (0, 0, WORKPIECE_SIZE[2] / 2, 0, 0, 0, 1),
                              WORKPIECE_SIZE, (0.35, 0.35, 0.38, 1.0), True))
    msg = t["visualization_msgs/msg/MarkerArray"](markers=markers)
    return bytes(typestore.serialize_cdr(msg, "visualization_msgs/msg/MarkerArray"))


def _cube_goal(typestore, raws: list[Raw]) -> list[float] | None:
    """The goal pose (x y z qx qy qz qw) from /task/config's ``task.cube_goal`` (x, y, yaw), if present."""
    if not raws:
        return None
    try:
        flat = json.loads(typestore.deserialize_cdr(raws[-1][1], "std_msgs/msg/String").data)
        x, y, yaw = (float(v) for v in flat["task.cube_goal"])
    except (ValueError, KeyError, TypeError):
        return None
    return [x, y, CUBE_SIZE / 2, 0.0, 0.0, float(np.sin(yaw / 2)), float(np.cos(yaw / 2))]


def scene_topics(inputs: SceneInputs, typestore) -> list[SceneTopic]:
    """The scene of a run, or nothing if no joint state was recorded (then there is no robot to show)."""
    msgs = inputs.messages
    if not msgs[JOINT_STATES]:
        return []
    youbot, lift = description.robot("youbot"), description.robot("lift")
    joints = _decode(typestore, msgs[JOINT_STATES], "sensor_msgs/msg/JointState")
    start = min(log for items in msgs.values() for log, _ in items[:1])
    robot_frames = _Frames()
    _joint_frames(youbot, joints, robot_frames)
    for log, odom in _decode(typestore, msgs[GROUND_TRUTH], "nav_msgs/msg/Odometry"):
        robot_frames.put(_stamp(odom) or log, log, (odom.header.frame_id, odom.child_frame_id), _pose7(odom.pose.pose))
    cubes = _decode(typestore, msgs[CUBE_POSE], "geometry_msgs/msg/PoseStamped")
    for log, pose in cubes:
        robot_frames.put(_stamp(pose) or log, log, (pose.header.frame_id, description.CUBE_FRAME), _pose7(pose.pose))
    lift_frames = _Frames()
    _joint_frames(lift, _decode(typestore, msgs[LIFT_JOINT_STATES], "sensor_msgs/msg/JointState"), lift_frames)
    has_lift = bool(msgs[LIFT_JOINT_STATES])

    tf: list[Raw] = []
    packers: dict[tuple, TFPacker] = {}
    for frames in (robot_frames, lift_frames):
        for stamp, poses in frames.by_stamp.items():
            key = tuple(poses)
            packer = packers.get(key) or packers.setdefault(key, TFPacker(key))
            tf.append((frames.log_ns[stamp], packer.pack(stamp, np.array(list(poses.values())))))
    tf.sort(key=lambda m: m[0])

    static = [(j.parent, j.child, [*j.xyz, *j.origin_quaternion]) for j in youbot.fixed_joints]
    if has_lift:
        x, y, _ = description.LIFT_STATION
        static += [(topics.ODOM_FRAME, description.LIFT_ROOT, [x, y, 0.0, *description.lift_station_quaternion()])]
        static += [(j.parent, j.child, [*j.xyz, *j.origin_quaternion]) for j in lift.fixed_joints]
    static_raw = TFPacker([(p, c) for p, c, _ in static]).pack(start, np.array([pose for *_, pose in static]))

    cube_start = _pose7(cubes[0][1].pose) if cubes else None
    out = [
        SceneTopic(ROBOT_DESCRIPTION, "std_msgs/msg/String", True,
                   [(start, _string_cdr(typestore, description.urdf_text("youbot")))]),
        SceneTopic(TF_STATIC, TF_TYPE, True, [(start, static_raw)]),
        SceneTopic(TF, TF_TYPE, False, tf),
        SceneTopic(MARKERS, "visualization_msgs/msg/MarkerArray", True,
                   [(start, _markers(typestore, start, cube_start, _cube_goal(typestore, msgs[TASK_CONFIG]), has_lift))]),
    ]
    if has_lift:
        out.insert(1, SceneTopic(LIFT_DESCRIPTION, "std_msgs/msg/String", True,
                                 [(start, _string_cdr(typestore, description.urdf_text("lift")))]))
    return out


def offered_qos(latched: bool) -> list:
    """What robot_state_publisher offers: reliable, transient-local depth 1 (latched) or volatile depth 100 (/tf)."""
    from rosbags.interfaces import Qos, QosDurability, QosHistory, QosLiveliness, QosReliability, QosTime

    never = QosTime(sec=0, nsec=0)
    return [Qos(QosHistory.KEEP_LAST, 1 if latched else TF_DEPTH, QosReliability.RELIABLE,
                QosDurability.TRANSIENT_LOCAL if latched else QosDurability.VOLATILE, never, never,
                QosLiveliness.AUTOMATIC, never, False)]


def write_scene(writer, inputs: SceneInputs, typestore) -> dict[str, int]:
    """Add the scene to an open rosbags Writer; returns messages written per topic."""
    counts = {}
    for item in scene_topics(inputs, typestore):
        conn = writer.add_connection(item.topic, item.msgtype, typestore=typestore,
                                     offered_qos_profiles=offered_qos(item.latched))
        for log_ns, raw in item.messages:
            writer.write(conn, log_ns, raw)
        counts[item.topic] = len(item.messages)
    return counts


def frames_of(by_topic: Mapping[str, Sequence]) -> set[str]:
    """Every child frame in TFMessages (decoded objects) of several topics: a check for tests and tools."""
    return {t.child_frame_id for msgs in by_topic.values() for m in msgs for t in m.transforms}
