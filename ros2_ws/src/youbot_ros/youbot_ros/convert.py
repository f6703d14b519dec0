"""Message <-> array conversions. No kinematics here: only packing and unpacking, plus
validation of what arrives (names, lengths, finite values), which raises InputError.

Time: tick k of a run at k_servo ticks per frame is stamped t_k = k·servo_period(k_servo) s,
as integer nanoseconds rounded once, the same way everywhere.

Per-tick messages: every builder takes ``out``, a message of its type to fill instead of making a
new one (rclpy serialises a message when it is published, so a node may reuse one per topic).
The fields that never change (joint names, frames, covariances, a trajectory's point times) are
written when the message is made and left alone after. Float arrays go in and out as
``array('d')`` built from the array's bytes: no Python loop over the elements either way.

Raw CDR (:mod:`youbot_ros.raw_cdr`, the tick's path): each per-tick builder has a ``*_fields``
twin that returns the message's numbers by field path (``{"position": q, ...}``), which the builder
writes into a message object and a :class:`~youbot_ros.raw_cdr.RawPublisher` patches into its
template's bytes, so both carry the same numbers. Every parser of a per-tick message also takes a
:class:`~youbot_ros.raw_cdr.Sample` of a ``raw=True`` subscription: read in place when its layout is
ours, else its deserialised message goes through the same checks as a message object.
"""

from __future__ import annotations

from array import array
from collections.abc import Sequence

import numpy as np
from builtin_interfaces.msg import Duration, Time
from geometry_msgs.msg import Pose, PoseStamped, Twist, TwistStamped
from nav_msgs.msg import Odometry, Path
from numpy.typing import ArrayLike, NDArray
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from youbot_core.errors import InputError
from youbot_core.model import (
    ARM_JOINT_NAMES,
    FINGER_JOINT_NAMES,
    N_ARM,
    WHEEL_JOINT_NAMES,
    finger_opening,
    gripper_state,
)
from youbot_core.se3 import SE3, planar_pose, quaternion_to_rotation, rotation_to_quaternion, rp_to_trans, yaw_of
from youbot_core.stamps import NS_PER_S, ns_to_stamp, seconds_to_ns, stamp_to_ns
from youbot_core.trajectory import FRAME_S
from youbot_ros import topics
from youbot_ros.raw_cdr import Sample
from youbot_ros.topics import BASE_FRAME, ODOM_FRAME, TRUTH_FRAME, WORLD_FRAME

#: Numbers of one message by field path (:mod:`youbot_ros.cdr_layout`'s paths): what a tick changes.
Fields = dict[str, NDArray[np.float64]]

NS_PER_FRAME = round(FRAME_S * NS_PER_S)  #: one animation frame (0.01 s), ns
#: Names of the 13 reference coordinates carried as "joints" of a JointTrajectory.
REFERENCE_NAMES = ("r11", "r12", "r13", "r21", "r22", "r23", "r31", "r32", "r33", "px", "py", "pz", "gripper")
#: /joint_states: the arm (rad), the wheels (rad) and the two fingers (m), in this order.
ROBOT_JOINT_NAMES = (*ARM_JOINT_NAMES, *WHEEL_JOINT_NAMES, *FINGER_JOINT_NAMES)
_N_BODY = N_ARM + len(WHEEL_JOINT_NAMES)  #: joints before the fingers
_ROBOT_JOINT_LIST = list(ROBOT_JOINT_NAMES)


def tick_to_ns(tick: int, k: int) -> int:
    """t_k in integer nanoseconds."""
    return (tick * NS_PER_FRAME) // k if (tick * NS_PER_FRAME) % k == 0 else round(tick * NS_PER_FRAME / k)


def ns_to_tick(ns: int, k: int) -> int:
    """The tick a stamp belongs to."""
    return round(ns * k / NS_PER_FRAME)


def ns_to_time(ns: int) -> Time:
    """builtin_interfaces/Time of integer nanoseconds (:func:`youbot_core.stamps.ns_to_stamp`)."""
    sec, nanosec = ns_to_stamp(ns)
    return Time(sec=sec, nanosec=nanosec)


def time_to_ns(t: Time) -> int:
    """Integer nanoseconds of a builtin_interfaces/Time (:func:`youbot_core.stamps.stamp_to_ns`)."""
    return stamp_to_ns(t.sec, t.nanosec)


def float64s(values: NDArray[np.float64] | Sequence[float]) -> array:
    """The ``array('d')`` rclpy stores a float64[] field as, built from the values' bytes.

    >>> float64s(np.array([0.5, -2.0]))
    array('d', [0.5, -2.0])
    """
    return array("d", np.ascontiguousarray(values, dtype=np.float64).tobytes())


def floats_of(field: array | Sequence[float]) -> NDArray[np.float64]:
    """A received float64[] field as a float array (a copy; the message may be reused).

    >>> floats_of(array("d", [1.0, 2.5]))
    array([1. , 2.5])
    """
    if isinstance(field, array) and field.typecode == "d":
        return np.frombuffer(field, dtype=np.float64).copy()
    return np.array(field, dtype=np.float64)


def _finite(values: NDArray[np.float64] | Sequence[float], what: str) -> NDArray[np.float64]:
    arr = np.asarray(values, dtype=float)
    if not np.all(np.isfinite(arr)):
        raise InputError(f"{what} contains NaN or inf")
    return arr


# --- joint states -----------------------------------------------------------------------


def robot_joint_state(
    stamp: Time, config: NDArray[np.float64], speeds: NDArray[np.float64], gripper: float, out: JointState | None = None
) -> JointState:
    """/joint_states: arm joints, wheels (positions rad, velocities rad/s) and the fingers (m, m/s) of the
    gripper state ``gripper`` (0 open, 1 closed; :func:`youbot_core.model.finger_opening`).

    ``out``: a message this function made before, filled again.
    """
    msg = out if out is not None else JointState(name=list(ROBOT_JOINT_NAMES))
    msg.header.stamp = stamp
    fields = robot_joint_fields(config, speeds, gripper)
    msg.position, msg.velocity = float64s(fields["position"]), float64s(fields["velocity"])
    return msg


def robot_joint_fields(config: NDArray[np.float64], speeds: NDArray[np.float64], gripper: float) -> Fields:
    """The numbers of :func:`robot_joint_state`: positions (θ, w rad; fingers m) and velocities.

    >>> f = robot_joint_fields(np.arange(12.0), np.ones(9), 0.0)
    >>> f["position"][:9].tolist() == list(range(3, 12)), len(f["position"]), f["velocity"][9:].tolist()
    (True, 11, [0.0, 0.0])
    """
    fingers = float(finger_opening(gripper))
    return {
        "position": np.concatenate([config[3:12], (fingers, fingers)]),
        "velocity": np.concatenate([speeds, (0.0, 0.0)]),
    }  # the kinematic fingers move within a tick


def _robot_joint_order(msg: JointState) -> list[int] | None:
    """Where θ1..θ5, w1..w4 and the two fingers sit in ``msg`` (None: in our order; a finger it lacks: -1);
    InputError if malformed."""
    names = list(msg.name)
    if len(msg.position) != len(names):
        raise InputError(f"joint state has {len(names)} names but {len(msg.position)} positions")
    if names == _ROBOT_JOINT_LIST:  # the order every node of ours publishes
        return None
    missing = [n for n in ROBOT_JOINT_NAMES[:_N_BODY] if n not in names]
    if missing:
        raise InputError(f"joint state is missing joints {missing}")
    unknown = [n for n in names if n not in ROBOT_JOINT_NAMES]
    if unknown:
        raise InputError(f"joint state has unknown joints {unknown}")
    index = {n: i for i, n in enumerate(names)}
    return [index[n] for n in ROBOT_JOINT_NAMES[:_N_BODY]] + [index.get(n, -1) for n in FINGER_JOINT_NAMES]


def parse_robot_joint_state(msg: JointState | Sample) -> tuple[NDArray[np.float64], NDArray[np.float64], float]:
    """(θ1..θ5, w1..w4, gripper state) from /joint_states, in any joint order; InputError if malformed.

    The gripper state (1 closed, 0 open) is :func:`youbot_core.model.gripper_state` of the fingers' mean
    opening; without finger joints the gripper reads 0 (open).
    """
    if isinstance(msg, Sample):
        if msg.fast:  # our names in our order (its layout is the template's)
            return _robot_positions(msg.values("position"), None)
        msg = msg.message()
    return _robot_positions(floats_of(msg.position), _robot_joint_order(msg))


def _robot_positions(
    positions: NDArray[np.float64], order: list[int] | None
) -> tuple[NDArray[np.float64], NDArray[np.float64], float]:
    if order is None:
        body, fingers = positions[:_N_BODY], positions[_N_BODY:]
    else:
        body = positions[order[:_N_BODY]]
        fingers = positions[[i for i in order[_N_BODY:] if i >= 0]]
    pos = _finite(body, "joint state position")
    gripper = float(gripper_state(float(np.mean(_finite(fingers, "finger position"))))) if len(fingers) else 0.0
    return pos[:N_ARM], pos[N_ARM:], gripper


def robot_wheel_speeds(msg: JointState | Sample) -> NDArray[np.float64]:
    """w1..w4 velocities (rad/s) of a joint state :func:`parse_robot_joint_state` accepted; NaN when it
    carries no velocities (one per name)."""
    if isinstance(msg, Sample):
        if msg.fast:
            return msg.values("velocity")[N_ARM:_N_BODY].copy()
        msg = msg.message()
    if len(msg.velocity) != len(msg.name):
        return np.full(len(WHEEL_JOINT_NAMES), np.nan)
    order = _robot_joint_order(msg)
    velocities = floats_of(msg.velocity)
    return velocities[N_ARM:_N_BODY] if order is None else velocities[order[N_ARM:_N_BODY]]


def command_joint_state(
    stamp: Time,
    names: Sequence[str],
    velocities: Sequence[float] = (),
    positions: Sequence[float] = (),
    out: JointState | None = None,
) -> JointState:
    """A JointState command: velocity field only (arm) or position only (gripper).

    ``out``: a command this function made before for the same ``names``, filled again.
    """
    msg = out if out is not None else JointState(name=list(names))
    msg.header.stamp = stamp
    msg.velocity = float64s(velocities)
    msg.position = float64s(positions)
    return msg


def parse_command(msg: JointState | Sample, names: Sequence[str], field: str) -> NDArray[np.float64]:
    """The ``field`` ('velocity' or 'position') values of ``names`` from a command; InputError if malformed.

    A :class:`~youbot_ros.raw_cdr.Sample` of a template that names ``names`` (its layout: those names, one
    ``field`` value each) is read from its bytes; any other is decoded and checked as a message.
    """
    if isinstance(msg, Sample):
        example = msg.template.example
        if msg.fast and list(example.name) == list(names) and len(getattr(example, field)) == len(names):
            return _finite(np.array(msg.values(field), dtype=np.float64), f"command {field}")
        msg = msg.message()
    values = floats_of(getattr(msg, field))
    if list(msg.name) != list(names) or len(values) != len(names):
        raise InputError(
            f"command must name {list(names)} with one {field} each, got {list(msg.name)} / {len(values)} values"
        )
    return _finite(values, f"command {field}")


#: /arm/command: the arm's joints (velocity commanded) and the fingers (position commanded), in this order.
ARM_COMMAND_NAMES = (*ARM_JOINT_NAMES, *FINGER_JOINT_NAMES)
_ARM_COMMAND_LIST = list(ARM_COMMAND_NAMES)
_NOT_COMMANDED = np.full(len(FINGER_JOINT_NAMES), np.nan)  # a field's value on a joint it does not command


def arm_command(
    stamp: Time, arm_speeds: NDArray[np.float64], gripper: float, out: JointState | None = None
) -> JointState:
    """/arm/command: the arm joint velocities (rad/s) and, riding in the same JointState as on a real arm
    with a gripper, the fingers' position targets (m) for the gripper state ``gripper`` (0 open, 1 closed).

    Every array has one entry per name, as sensor_msgs/JointState asks; NaN marks a field a joint is not
    commanded in (the arm's positions, the fingers' velocities). Fixed size: 7 names, 7 + 7 values.

    >>> msg = arm_command(Time(sec=1), np.arange(5.0), 1.0)
    >>> list(msg.velocity[:5]), list(msg.position[5:])
    ([0.0, 1.0, 2.0, 3.0, 4.0], [0.0, 0.0])
    """
    msg = out if out is not None else JointState(name=list(ARM_COMMAND_NAMES))
    msg.header.stamp = stamp
    fields = arm_command_fields(arm_speeds, gripper)
    msg.velocity, msg.position = float64s(fields["velocity"]), float64s(fields["position"])
    return msg


def arm_command_fields(arm_speeds: NDArray[np.float64], gripper: float) -> Fields:
    """The numbers of :func:`arm_command`: velocities (rad/s; NaN for the fingers) and positions (NaN for
    the arm; the fingers' targets, m)."""
    fingers = float(finger_opening(gripper))
    return {
        "velocity": np.concatenate([arm_speeds, _NOT_COMMANDED]),
        "position": np.concatenate([np.full(N_ARM, np.nan), (fingers, fingers)]),
    }


def parse_arm_command(msg: JointState | Sample) -> tuple[NDArray[np.float64], float | None]:
    """(θ̇1..θ̇5 rad/s, gripper state or None) of an /arm/command, in any joint order; InputError if malformed.

    The arm joints must all be there with finite velocities; the fingers' finite position targets (their
    mean) give the gripper state (:func:`youbot_core.model.gripper_state`). A command without finger
    joints commands the arm only (None: the gripper stays as it is).
    """
    if isinstance(msg, Sample):
        if msg.fast:  # our 7 names, 7 + 7 values
            return _arm_command_of(msg.values("velocity")[:N_ARM], msg.values("position")[N_ARM:])
        msg = msg.message()
    names = list(msg.name)
    velocity, position = floats_of(msg.velocity), floats_of(msg.position)
    if names == _ARM_COMMAND_LIST and len(velocity) == len(names) and len(position) == len(names):
        speeds, fingers = velocity[:N_ARM], position[N_ARM:]  # the layout every controller of ours publishes
    else:
        index = {n: i for i, n in enumerate(names)}
        missing = [n for n in ARM_JOINT_NAMES if n not in index]
        if missing or len(velocity) != len(names):
            raise InputError(
                f"arm command must name {list(ARM_JOINT_NAMES)} with one velocity each (and may name "
                f"{list(FINGER_JOINT_NAMES)} with a position each), got {names} / {len(velocity)} "
                "velocities"
            )
        speeds = velocity[[index[n] for n in ARM_JOINT_NAMES]]
        given = [index[n] for n in FINGER_JOINT_NAMES if n in index]
        if given and len(position) != len(names):
            raise InputError(f"arm command names the fingers but has {len(position)} positions for {len(names)} names")
        fingers = position[given]
    return _arm_command_of(speeds, fingers)


def _arm_command_of(
    speeds: NDArray[np.float64], fingers: NDArray[np.float64]
) -> tuple[NDArray[np.float64], float | None]:
    speeds = _finite(speeds, "arm command velocity")
    if not len(fingers):
        return speeds, None
    return speeds, float(gripper_state(float(np.mean(_finite(fingers, "finger position target")))))


# --- poses, odometry, twists ---------------------------------------------------------------


def se3_to_pose7(T: SE3) -> NDArray[np.float64]:
    """A transform as the 7 numbers of a geometry_msgs/Pose: position x y z (m), then the unit
    quaternion x y z w (w ≥ 0, :func:`youbot_core.se3.rotation_to_quaternion`).

    >>> se3_to_pose7(planar_pose(1.0, 2.0, np.pi / 2)).round(6).tolist()
    [1.0, 2.0, 0.0, 0.0, 0.0, 0.707107, 0.707107]
    """
    return np.concatenate([T[:3, 3], rotation_to_quaternion(T[:3, :3])])


#: Below this norm a quaternion has no direction: a Pose with it is refused, not normalised.
ZERO_QUATERNION = 1e-9


def pose7_to_se3(pose7: NDArray[np.float64] | Sequence[float]) -> SE3:
    """The transform of a Pose's 7 numbers (x y z, quaternion x y z w; normalised here); InputError if
    non-finite or the quaternion's norm is below :data:`ZERO_QUATERNION`.

    >>> T = planar_pose(1.0, 2.0, 0.5)
    >>> bool(np.allclose(pose7_to_se3(se3_to_pose7(T)), T, atol=1e-15))
    True
    >>> pose7_to_se3([0, 0, 0, 0, 0, 0, 0])
    Traceback (most recent call last):
    youbot_core.errors.InputError: pose orientation is a zero quaternion
    """
    q = _finite(pose7[3:7], "pose orientation")
    if np.linalg.norm(q) < ZERO_QUATERNION:
        raise InputError("pose orientation is a zero quaternion")
    return rp_to_trans(quaternion_to_rotation(q), _finite(pose7[:3], "pose position"))


def pose_msg(T: SE3, out: Pose | None = None) -> Pose:
    """geometry_msgs/Pose of a transform (``out``: a Pose to fill)."""
    p = out if out is not None else Pose()
    (p.position.x, p.position.y, p.position.z, p.orientation.x, p.orientation.y, p.orientation.z, p.orientation.w) = (
        se3_to_pose7(T).tolist()
    )
    return p


def pose_to_se3(p: Pose) -> SE3:
    """The transform of a geometry_msgs/Pose; InputError if non-finite or a zero quaternion."""
    return pose7_to_se3(
        [p.position.x, p.position.y, p.position.z, p.orientation.x, p.orientation.y, p.orientation.z, p.orientation.w]
    )


def pose_stamped(stamp: Time, T: SE3, frame: str = ODOM_FRAME, out: PoseStamped | None = None) -> PoseStamped:
    """geometry_msgs/PoseStamped (``out``: one made before for the same ``frame``, filled again)."""
    msg = out if out is not None else PoseStamped()
    msg.header.stamp = stamp
    if out is None:
        msg.header.frame_id = frame
    pose_msg(T, msg.pose)
    return msg


def pose_stamped_fields(T: SE3) -> Fields:
    """The numbers of :func:`pose_stamped`: the pose's 7 (:func:`se3_to_pose7`)."""
    return {"pose": se3_to_pose7(T)}


def _diagonal(variances: ArrayLike) -> list[float]:
    """A 6x6 covariance, row-major, of its diagonal."""
    return [float(v) for v in np.diag(np.asarray(variances, dtype=float)).reshape(36)]


#: The ground truth is exact: its covariance is zero.
_EXACT = _diagonal(np.zeros(6))


def odometry_msg(
    stamp: Time,
    q: NDArray[np.float64],
    planar_twist: NDArray[np.float64],
    out: Odometry | None = None,
    *,
    pose_variance: Sequence[float] | None = None,
    twist_variance: Sequence[float] | None = None,
) -> Odometry:
    """nav_msgs/Odometry in odom -> base_footprint (REP-105: the odometry's estimate) for chassis (φ, x, y)
    and body twist (ω, vx, vy), with the diagonal covariances given (x y z roll pitch yaw; m^2, rad^2:
    :class:`youbot_core.odometry.OdometryUncertainty`). ``out``: a message this function made before, filled
    again (its covariances kept unless given).

    >>> msg = odometry_msg(Time(), np.zeros(3), np.zeros(3), pose_variance=[4e-4] * 6, twist_variance=[1e-4] * 6)
    >>> (msg.header.frame_id, msg.child_frame_id, float(msg.pose.covariance[0]), float(msg.pose.covariance[35]))
    ('odom', 'base_footprint', 0.0004, 0.0004)
    """
    msg = out
    if msg is None:
        msg = Odometry()
        msg.header.frame_id = ODOM_FRAME
        msg.child_frame_id = BASE_FRAME
    msg.header.stamp = stamp
    if pose_variance is not None:
        msg.pose.covariance = _diagonal(pose_variance)
    if twist_variance is not None:
        msg.twist.covariance = _diagonal(twist_variance)
    pose_msg(planar_pose(float(q[1]), float(q[2]), float(q[0])), msg.pose.pose)
    planar_twist_msg(planar_twist, msg.twist.twist)
    return msg


def odometry_fields(
    q: NDArray[np.float64],
    planar_twist: NDArray[np.float64],
    *,
    pose_variance: Sequence[float] | None = None,
    twist_variance: Sequence[float] | None = None,
) -> Fields:
    """The numbers of :func:`odometry_msg` (and :func:`truth_msg`, its covariances left out): the pose's 7,
    the twist's 6 (linear, angular) and the 6x6 covariances given, row-major."""
    fields = {
        "pose.pose": se3_to_pose7(planar_pose(float(q[1]), float(q[2]), float(q[0]))),
        "twist.twist": planar_twist6(planar_twist),
    }
    if pose_variance is not None:
        fields["pose.covariance"] = np.diag(np.asarray(pose_variance, dtype=float)).reshape(36)
    if twist_variance is not None:
        fields["twist.covariance"] = np.diag(np.asarray(twist_variance, dtype=float)).reshape(36)
    return fields


def truth_msg(
    stamp: Time, q: NDArray[np.float64], planar_twist: NDArray[np.float64], out: Odometry | None = None
) -> Odometry:
    """/ground_truth/odom: the plant's true chassis pose as nav_msgs/Odometry in world -> base_footprint_truth,
    its own frames (REP-105 keeps odom -> base_footprint for the odometry's estimate), covariance zero.

    >>> msg = truth_msg(Time(), np.zeros(3), np.zeros(3))
    >>> (msg.header.frame_id, msg.child_frame_id, float(max(msg.pose.covariance)))
    ('world', 'base_footprint_truth', 0.0)
    """
    msg = out
    if msg is None:
        msg = odometry_msg(stamp, q, planar_twist)
        msg.header.frame_id, msg.child_frame_id = WORLD_FRAME, TRUTH_FRAME
        msg.pose.covariance = msg.twist.covariance = _EXACT
    return odometry_msg(stamp, q, planar_twist, out=msg)


def parse_odometry(msg: Odometry | Sample) -> NDArray[np.float64]:
    """Chassis (φ, x, y) from nav_msgs/Odometry."""
    if isinstance(msg, Sample):
        T = pose7_to_se3(msg.values("pose.pose")) if msg.fast else pose_to_se3(msg.message().pose.pose)
    else:
        T = pose_to_se3(msg.pose.pose)
    return np.array([yaw_of(T), T[0, 3], T[1, 3]])


def planar_twist_msg(planar: NDArray[np.float64], out: Twist | None = None) -> Twist:
    """geometry_msgs/Twist of a planar body twist (ω_z rad/s, v_x, v_y m/s); ``out``: a planar Twist to fill."""
    t = out if out is not None else Twist()
    t.angular.z, t.linear.x, t.linear.y = np.asarray(planar, dtype=float)[:3].tolist()
    return t


def planar_twist6(planar: NDArray[np.float64]) -> NDArray[np.float64]:
    """A Twist's 6 numbers (linear x y z m/s, angular x y z rad/s) of a planar body twist (ω_z, v_x, v_y).

    >>> planar_twist6(np.array([0.5, 1.0, 2.0])).tolist()
    [1.0, 2.0, 0.0, 0.0, 0.0, 0.5]
    """
    w, vx, vy = np.asarray(planar, dtype=float)[:3]
    return np.array([vx, vy, 0.0, 0.0, 0.0, w])


def parse_planar_twist(t: Twist | NDArray[np.float64]) -> NDArray[np.float64]:
    """(ω_z, v_x, v_y) of a Twist or its 6 numbers (linear, angular); InputError if non-finite or not planar."""
    six = (
        t if isinstance(t, np.ndarray) else [t.linear.x, t.linear.y, t.linear.z, t.angular.x, t.angular.y, t.angular.z]
    )
    values = _finite([six[5], six[0], six[1], six[2], six[3], six[4]], "twist")
    if np.any(np.abs(values[3:]) > 1e-9):
        raise InputError(
            f"the chassis moves in the plane: twist linear.z, angular.x, angular.y must be 0, got {values[3:].tolist()}"
        )
    return values[:3]


def cmd_vel_msg(
    stamp: Time, planar: NDArray[np.float64], *, stamped: bool = True, out: TwistStamped | Twist | None = None
) -> TwistStamped | Twist:
    """/cmd_vel: the chassis body twist (ω_z rad/s, v_x, v_y m/s) as geometry_msgs/TwistStamped in
    base_footprint, stamped t_k (Jazzy's default), or a plain Twist when not ``stamped`` (old consumers).

    >>> cmd_vel_msg(Time(sec=2), np.array([0.5, 0.1, 0.0])).header.frame_id
    'base_footprint'
    """
    if not stamped:
        return planar_twist_msg(planar, out)
    msg = out
    if msg is None:
        msg = TwistStamped()
        msg.header.frame_id = BASE_FRAME
    msg.header.stamp = stamp
    planar_twist_msg(planar, msg.twist)
    return msg


def cmd_vel_fields(planar: NDArray[np.float64], *, stamped: bool = True) -> Fields:
    """The numbers of :func:`cmd_vel_msg`: the twist's 6 (a plain Twist's linear and angular)."""
    six = planar_twist6(planar)
    return {"twist": six} if stamped else {"linear": six[:3], "angular": six[3:]}


def parse_cmd_vel(msg: TwistStamped | Twist | Sample) -> NDArray[np.float64]:
    """(ω_z, v_x, v_y) of a /cmd_vel, stamped or not (:func:`parse_planar_twist`)."""
    if isinstance(msg, Sample):
        if msg.fast:
            stamped = msg.template.stamp_path is not None
            return parse_planar_twist(
                msg.values("twist") if stamped else np.concatenate([msg.values("linear"), msg.values("angular")])
            )
        msg = msg.message()
    return parse_planar_twist(msg.twist if isinstance(msg, TwistStamped) else msg)


def twist_stamped(stamp: Time, twist6: NDArray[np.float64], out: TwistStamped | None = None) -> TwistStamped:
    """TwistStamped of a 6-vector (ω, v), e.g. X_err (``out``: one made before, filled again)."""
    msg = out
    if msg is None:
        msg = TwistStamped()
        msg.header.frame_id = "end_effector"
    msg.header.stamp = stamp
    vx, vy, vz, wx, wy, wz = twist_stamped_fields(twist6)["twist"].tolist()
    msg.twist.angular.x, msg.twist.angular.y, msg.twist.angular.z = wx, wy, wz
    msg.twist.linear.x, msg.twist.linear.y, msg.twist.linear.z = vx, vy, vz
    return msg


def twist_stamped_fields(twist6: NDArray[np.float64]) -> Fields:
    """The numbers of :func:`twist_stamped`: (ω, v) as a Twist's 6, linear first.

    >>> twist_stamped_fields(np.arange(6.0))["twist"].tolist()
    [3.0, 4.0, 5.0, 0.0, 1.0, 2.0]
    """
    t = np.asarray(twist6, dtype=float)
    return {"twist": np.concatenate([t[3:6], t[:3]])}


# --- reference trajectories ------------------------------------------------------------------


def rows_to_trajectory(
    stamp: Time, rows: NDArray[np.float64], dt: float, out: JointTrajectory | None = None
) -> JointTrajectory:
    """JointTrajectory of reference rows (r11..pz, gripper): point i at time_from_start i·dt.

    ``out``: a trajectory this function made before with as many rows and the same ``dt``, filled again.
    """
    msg = out
    if msg is None or len(msg.points) != len(rows):
        msg = JointTrajectory()
        msg.header.frame_id = ODOM_FRAME
        msg.joint_names = list(REFERENCE_NAMES)
        points = []
        for i in range(len(rows)):
            sec, nanosec = ns_to_stamp(seconds_to_ns(i * dt))
            points.append(JointTrajectoryPoint(time_from_start=Duration(sec=sec, nanosec=nanosec)))
        msg.points = points
    msg.header.stamp = stamp
    for pt, row in zip(msg.points, rows, strict=True):
        pt.positions = float64s(row)
    return msg


def trajectory_fields(rows: NDArray[np.float64]) -> Fields:
    """The numbers of :func:`rows_to_trajectory`: point i's positions, row i."""
    return {f"points[{i}].positions": np.asarray(row, dtype=float) for i, row in enumerate(rows)}


def trajectory_to_rows(msg: JointTrajectory | Sample) -> NDArray[np.float64]:
    """(n, 13) reference rows from a JointTrajectory; InputError if malformed."""
    if isinstance(msg, Sample):
        if msg.fast:  # our 13 names, the template's points of 13 positions each
            return _finite(msg.stack("points[].positions"), "reference")
        msg = msg.message()
    if list(msg.joint_names) != list(REFERENCE_NAMES):
        raise InputError(f"reference must name {list(REFERENCE_NAMES)}, got {list(msg.joint_names)}")
    if not msg.points or any(len(p.positions) != len(REFERENCE_NAMES) for p in msg.points):
        raise InputError(f"reference points must have {len(REFERENCE_NAMES)} positions each")
    return _finite(np.array([floats_of(p.positions) for p in msg.points]), "reference")


def path_msg(stamp: Time, rows: NDArray[np.float64], dt: float, every: int = 1) -> Path:
    """nav_msgs/Path of reference rows, every ``every``-th row (for visualisation)."""
    from youbot_core.se3 import row_to_se3

    msg = Path()
    msg.header.stamp = stamp
    msg.header.frame_id = ODOM_FRAME
    msg.poses = [
        pose_stamped(ns_to_time(seconds_to_ns(i * dt)), row_to_se3(rows[i])) for i in range(0, len(rows), every)
    ]
    return msg


# --- the tick's messages as raw CDR templates ----------------------------------------------------


def tick_example(topic: str, *, stamped: bool = True, dt: float = FRAME_S):
    """The message of a per-tick topic (:mod:`youbot_ros.topics` constant) as our nodes publish it, its
    numbers zero: what :class:`youbot_ros.raw_cdr.CdrTemplate` keeps (names, frames, covariances, point
    times) and ``*_fields`` patch. ``stamped``: /cmd_vel as TwistStamped (else a plain Twist); ``dt``: the
    reference's point spacing (s).

    >>> list(tick_example(topics.ARM_COMMAND).name) == list(ARM_COMMAND_NAMES)
    True
    """
    from rosgraph_msgs.msg import Clock

    zero = Time()
    builders = {
        topics.CLOCK: Clock,
        topics.JOINT_STATES: lambda: robot_joint_state(zero, np.zeros(12), np.zeros(len(ROBOT_JOINT_NAMES) - 2), 0.0),
        topics.GROUND_TRUTH: lambda: truth_msg(zero, np.zeros(3), np.zeros(3)),
        topics.CUBE_POSE: lambda: pose_stamped(zero, np.eye(4)),
        topics.ODOM: lambda: odometry_msg(zero, np.zeros(3), np.zeros(3)),
        topics.REFERENCE: lambda: rows_to_trajectory(zero, np.zeros((2, len(REFERENCE_NAMES))), dt),
        topics.ARM_COMMAND: lambda: arm_command(zero, np.zeros(N_ARM), 0.0),
        topics.CMD_VEL: lambda: cmd_vel_msg(zero, np.zeros(3), stamped=stamped),
        topics.EE_ERROR: lambda: twist_stamped(zero, np.zeros(6)),
    }
    if topic not in builders:
        raise KeyError(f"{topic!r} is no per-tick topic; they are {', '.join(builders)}")
    return builders[topic]()
