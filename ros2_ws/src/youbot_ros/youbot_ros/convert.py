"""Message <-> array conversions. No kinematics here: only packing and unpacking, plus
validation of what arrives (names, lengths, finite values), which raises InputError.

Time: tick k of a run at k_servo ticks per frame is stamped t_k = k·servo_period(k_servo) s,
as integer nanoseconds rounded once, the same way everywhere.

Per-tick messages: every builder takes ``out``, a message of its type to fill instead of making a
new one (rclpy serialises a message when it is published, so a node may reuse one per topic).
The fields that never change (joint names, frames, covariances, a trajectory's point times) are
written when the message is made and left alone after. Float arrays go in and out as
``array('d')`` built from the array's bytes: no Python loop over the elements either way.
"""

from __future__ import annotations

from array import array
from collections.abc import Sequence

import numpy as np
from builtin_interfaces.msg import Duration, Time
from geometry_msgs.msg import Pose, PoseStamped, Twist, TwistStamped
from nav_msgs.msg import Odometry, Path
from numpy.typing import NDArray
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from youbot_core.errors import InputError
from youbot_core.model import ARM_JOINT_NAMES, GRIPPER_JOINT_NAME, N_ARM, WHEEL_JOINT_NAMES
from youbot_core.se3 import SE3, planar_pose, quaternion_to_rotation, rotation_to_quaternion, rp_to_trans, yaw_of
from youbot_core.stamps import NS_PER_S, ns_to_stamp, seconds_to_ns, stamp_to_ns
from youbot_core.trajectory import FRAME_S
from youbot_ros.topics import BASE_FRAME, ODOM_FRAME

NS_PER_FRAME = round(FRAME_S * NS_PER_S)  #: one animation frame (0.01 s), ns
#: Names of the 13 reference coordinates carried as "joints" of a JointTrajectory.
REFERENCE_NAMES = ("r11", "r12", "r13", "r21", "r22", "r23", "r31", "r32", "r33", "px", "py", "pz", "gripper")
ROBOT_JOINT_NAMES = (*ARM_JOINT_NAMES, *WHEEL_JOINT_NAMES, GRIPPER_JOINT_NAME)
_ROBOT_JOINT_LIST = list(ROBOT_JOINT_NAMES)
#: Odometry covariance (diagonal, x y z roll pitch yaw): planar pose from wheel
#: integration; z, roll and pitch are fixed by the floor, so they get a tiny variance.
ODOM_POSE_VARIANCE = (1e-4, 1e-4, 1e-9, 1e-9, 1e-9, 1e-3)
ODOM_TWIST_VARIANCE = (1e-4, 1e-4, 1e-9, 1e-9, 1e-9, 1e-3)
_POSE_COVARIANCE = [float(v) for v in np.diag(ODOM_POSE_VARIANCE).reshape(36)]
_TWIST_COVARIANCE = [float(v) for v in np.diag(ODOM_TWIST_VARIANCE).reshape(36)]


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


def float64s(values: "NDArray[np.float64] | Sequence[float]") -> array:
    """The ``array('d')`` rclpy stores a float64[] field as, built from the values' bytes.

    >>> float64s(np.array([0.5, -2.0]))
    array('d', [0.5, -2.0])
    """
    return array("d", np.ascontiguousarray(values, dtype=np.float64).tobytes())


def floats_of(field: "array | Sequence[float]") -> NDArray[np.float64]:
    """A received float64[] field as a float array (a copy; the message may be reused).

    >>> floats_of(array("d", [1.0, 2.5]))
    array([1. , 2.5])
    """
    if isinstance(field, array) and field.typecode == "d":
        return np.frombuffer(field, dtype=np.float64).copy()
    return np.array(field, dtype=np.float64)


def _finite(values: "NDArray[np.float64] | Sequence[float]", what: str) -> NDArray[np.float64]:
    arr = np.asarray(values, dtype=float)
    if not np.all(np.isfinite(arr)):
        raise InputError(f"{what} contains NaN or inf")
    return arr


# --- joint states -----------------------------------------------------------------------

def robot_joint_state(stamp: Time, config: NDArray[np.float64], speeds: NDArray[np.float64], gripper: float,
                      out: JointState | None = None) -> JointState:
    """/joint_states: arm joints, wheels (positions rad, velocities rad/s) and the gripper (0/1).

    ``out``: a message this function made before, filled again.
    """
    msg = out if out is not None else JointState(name=list(ROBOT_JOINT_NAMES))
    msg.header.stamp = stamp
    msg.position = float64s(np.append(config[3:12], gripper))
    msg.velocity = float64s(np.append(speeds, 0.0))
    return msg


def _robot_joint_order(msg: JointState) -> list[int] | None:
    """Where θ1..θ5, w1..w4 and the gripper sit in ``msg`` (None: in our order); InputError if malformed."""
    names = list(msg.name)
    if len(msg.position) != len(names):
        raise InputError(f"joint state has {len(names)} names but {len(msg.position)} positions")
    if names == _ROBOT_JOINT_LIST:  # the order every node of ours publishes
        return None
    missing = [n for n in ROBOT_JOINT_NAMES[:-1] if n not in names]
    if missing:
        raise InputError(f"joint state is missing joints {missing}")
    unknown = [n for n in names if n not in ROBOT_JOINT_NAMES]
    if unknown:
        raise InputError(f"joint state has unknown joints {unknown}")
    index = {n: i for i, n in enumerate(names)}
    return [index[n] for n in ROBOT_JOINT_NAMES[:-1]] + [index.get(GRIPPER_JOINT_NAME, -1)]


def parse_robot_joint_state(msg: JointState) -> tuple[NDArray[np.float64], NDArray[np.float64], float]:
    """(θ1..θ5, w1..w4, gripper) from /joint_states, in any joint order; InputError if malformed.

    Without a gripper joint the gripper reads 0 (open).
    """
    order = _robot_joint_order(msg)
    positions = floats_of(msg.position)
    if order is not None:
        gripper = positions[order[-1]] if order[-1] >= 0 else 0.0
        positions = np.append(positions[order[:-1]], gripper)
    pos = _finite(positions[:-1], "joint state position")
    return pos[:N_ARM], pos[N_ARM:], float(positions[-1])


def robot_wheel_speeds(msg: JointState) -> NDArray[np.float64]:
    """w1..w4 velocities (rad/s) of a joint state :func:`parse_robot_joint_state` accepted; NaN when it
    carries no velocities (one per name)."""
    if len(msg.velocity) != len(msg.name):
        return np.full(len(WHEEL_JOINT_NAMES), np.nan)
    order = _robot_joint_order(msg)
    velocities = floats_of(msg.velocity)
    return velocities[N_ARM:N_ARM + len(WHEEL_JOINT_NAMES)] if order is None else velocities[order[N_ARM:-1]]


def command_joint_state(stamp: Time, names: Sequence[str], velocities: Sequence[float] = (),
                        positions: Sequence[float] = (), out: JointState | None = None) -> JointState:
    """A JointState command: velocity field only (arm) or position only (gripper).

    ``out``: a command this function made before for the same ``names``, filled again.
    """
    msg = out if out is not None else JointState(name=list(names))
    msg.header.stamp = stamp
    msg.velocity = float64s(velocities)
    msg.position = float64s(positions)
    return msg


def parse_command(msg: JointState, names: Sequence[str], field: str) -> NDArray[np.float64]:
    """The ``field`` ('velocity' or 'position') values of ``names`` from a command; InputError if malformed."""
    values = floats_of(getattr(msg, field))
    if list(msg.name) != list(names) or len(values) != len(names):
        raise InputError(f"command must name {list(names)} with one {field} each, got {list(msg.name)} / {len(values)} values")
    return _finite(values, f"command {field}")


# --- poses, odometry, twists ---------------------------------------------------------------

def pose_msg(T: SE3, out: Pose | None = None) -> Pose:
    """geometry_msgs/Pose of a transform (``out``: a Pose to fill)."""
    p = out if out is not None else Pose()
    p.position.x, p.position.y, p.position.z = T[:3, 3].tolist()
    p.orientation.x, p.orientation.y, p.orientation.z, p.orientation.w = rotation_to_quaternion(T[:3, :3]).tolist()
    return p


def pose_to_se3(p: Pose) -> SE3:
    """The transform of a geometry_msgs/Pose; InputError if non-finite or a zero quaternion."""
    q = _finite([p.orientation.x, p.orientation.y, p.orientation.z, p.orientation.w], "pose orientation")
    if np.linalg.norm(q) < 1e-9:
        raise InputError("pose orientation is a zero quaternion")
    xyz = _finite([p.position.x, p.position.y, p.position.z], "pose position")
    return rp_to_trans(quaternion_to_rotation(q), xyz)


def pose_stamped(stamp: Time, T: SE3, frame: str = ODOM_FRAME, out: PoseStamped | None = None) -> PoseStamped:
    """geometry_msgs/PoseStamped (``out``: one made before for the same ``frame``, filled again)."""
    msg = out if out is not None else PoseStamped()
    msg.header.stamp = stamp
    if out is None:
        msg.header.frame_id = frame
    pose_msg(T, msg.pose)
    return msg


def odometry_msg(stamp: Time, q: NDArray[np.float64], planar_twist: NDArray[np.float64],
                 out: Odometry | None = None) -> Odometry:
    """nav_msgs/Odometry in odom -> base_footprint for chassis (φ, x, y) and body twist (ω, vx, vy).

    ``out``: a message this function made before, filled again.
    """
    msg = out
    if msg is None:
        msg = Odometry()
        msg.header.frame_id = ODOM_FRAME
        msg.child_frame_id = BASE_FRAME
        msg.pose.covariance = _POSE_COVARIANCE
        msg.twist.covariance = _TWIST_COVARIANCE
    msg.header.stamp = stamp
    pose_msg(planar_pose(float(q[1]), float(q[2]), float(q[0])), msg.pose.pose)
    planar_twist_msg(planar_twist, msg.twist.twist)
    return msg


def parse_odometry(msg: Odometry) -> NDArray[np.float64]:
    """Chassis (φ, x, y) from nav_msgs/Odometry."""
    T = pose_to_se3(msg.pose.pose)
    return np.array([yaw_of(T), T[0, 3], T[1, 3]])


def planar_twist_msg(planar: NDArray[np.float64], out: Twist | None = None) -> Twist:
    """geometry_msgs/Twist of a planar body twist (ω_z rad/s, v_x, v_y m/s); ``out``: a planar Twist to fill."""
    t = out if out is not None else Twist()
    t.angular.z, t.linear.x, t.linear.y = np.asarray(planar, dtype=float)[:3].tolist()
    return t


def parse_planar_twist(t: Twist) -> NDArray[np.float64]:
    """(ω_z, v_x, v_y) of a Twist; InputError if non-finite or not planar."""
    values = _finite([t.angular.z, t.linear.x, t.linear.y, t.linear.z, t.angular.x, t.angular.y], "twist")
    if np.any(np.abs(values[3:]) > 1e-9):
        raise InputError(f"the chassis moves in the plane: twist linear.z, angular.x, angular.y must be 0, got {values[3:].tolist()}")
    return values[:3]


def twist_stamped(stamp: Time, twist6: NDArray[np.float64], out: TwistStamped | None = None) -> TwistStamped:
    """TwistStamped of a 6-vector (ω, v), e.g. X_err (``out``: one made before, filled again)."""
    msg = out
    if msg is None:
        msg = TwistStamped()
        msg.header.frame_id = "end_effector"
    msg.header.stamp = stamp
    wx, wy, wz, vx, vy, vz = np.asarray(twist6, dtype=float).tolist()
    msg.twist.angular.x, msg.twist.angular.y, msg.twist.angular.z = wx, wy, wz
    msg.twist.linear.x, msg.twist.linear.y, msg.twist.linear.z = vx, vy, vz
    return msg


# --- reference trajectories ------------------------------------------------------------------

def rows_to_trajectory(stamp: Time, rows: NDArray[np.float64], dt: float,
                       out: JointTrajectory | None = None) -> JointTrajectory:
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
            points.append(JointTrajectoryPoint(
                time_from_start=Duration(sec=sec, nanosec=nanosec)))
        msg.points = points
    msg.header.stamp = stamp
    for pt, row in zip(msg.points, rows):
        pt.positions = float64s(row)
    return msg


def trajectory_to_rows(msg: JointTrajectory) -> NDArray[np.float64]:
    """(n, 13) reference rows from a JointTrajectory; InputError if malformed."""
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
    msg.poses = [pose_stamped(ns_to_time(seconds_to_ns(i * dt)), row_to_se3(rows[i])) for i in range(0, len(rows), every)]
    return msg
