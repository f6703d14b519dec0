"""The KUKA youBot model: every robot constant is defined here, once.

Frames (Modern Robotics capstone): {s} the floor frame, {b} the chassis frame
0.0963 m above the floor, {0} the arm base, {e} the end-effector. The robot
configuration is the 12-vector (φ, x, y, θ1..θ5, w1..w4); wheels are numbered
1 front-left, 2 front-right, 3 rear-right, 4 rear-left.

>>> T = end_effector_pose(np.zeros(8))
>>> np.round(T[:3, 3], 4)  # arm straight up at the home pose
array([0.1992, 0.    , 0.7535])
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from youbot_core.se3 import SE3, adjoint, planar_pose, trans_inv

#: Half of the front-back wheel separation (m): 2l = 0.47 m.
HALF_LENGTH_L = 0.235
#: Half of the side-to-side wheel separation (m): 2w = 0.30 m.
HALF_WIDTH_W = 0.15
#: Mecanum wheel radius (m).
WHEEL_RADIUS_R = 0.0475
#: Height of the chassis frame {b} above the floor (m).
CHASSIS_HEIGHT = 0.0963
#: The base's outline on the floor, centred on {b} (m): the real youBot's 0.58 m × 0.38 m, wheels
#: included (KUKA's data sheet). What a keep-out zone must keep out, not a kinematic constant.
FOOTPRINT_LENGTH = 0.58
FOOTPRINT_WIDTH = 0.38

#: {0}, the arm base, in the chassis frame {b}. (The thesis text swaps this with M0e.)
T_B0: SE3 = np.array([[1.0, 0.0, 0.0, 0.1662], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0026], [0.0, 0.0, 0.0, 1.0]])
#: {e} in {0} at the arm's home configuration θ = 0.
M_0E: SE3 = np.array([[1.0, 0.0, 0.0, 0.033], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.6546], [0.0, 0.0, 0.0, 1.0]])
#: Body-frame screw axes B1..B5 as columns (6×5), expressed in {e} at home.
B_LIST = np.array(
    [
        [0.0, 0.0, 1.0, 0.0, 0.033, 0.0],
        [0.0, -1.0, 0.0, -0.5076, 0.0, 0.0],
        [0.0, -1.0, 0.0, -0.3526, 0.0, 0.0],
        [0.0, -1.0, 0.0, -0.2176, 0.0, 0.0],
        [0.0, 0.0, 1.0, 0.0, 0.0, 0.0],
    ]
).T

N_ARM = 5
N_WHEELS = 4
#: Length of a robot configuration (φ, x, y, θ1..θ5, w1..w4).
CONFIG_LEN = 3 + N_ARM + N_WHEELS
#: Length of a control vector (θ̇1..θ̇5, u1..u4).
CONTROLS_LEN = N_ARM + N_WHEELS

ARM_JOINT_NAMES = tuple(f"arm_joint_{i}" for i in range(1, N_ARM + 1))
#: ROS joint names of wheels 1..4 (front-left, front-right, rear-right, rear-left).
WHEEL_JOINT_NAMES = ("wheel_fl", "wheel_fr", "wheel_rr", "wheel_rl")
#: The gripper's two finger joints (prismatic), as on a real youBot's /joint_states: each finger's opening
#: from its closed position, m (0: on the cube's faces; FINGER_TRAVEL: open).
FINGER_JOINT_NAMES = ("gripper_finger_joint_l", "gripper_finger_joint_r")
#: Each finger moves this far from closed to open (the real youBot's finger travel), m.
FINGER_TRAVEL = 0.0115


def finger_opening(gripper: ArrayLike) -> NDArray[np.float64]:
    """Each finger's opening (m) for the capstone's gripper state (0 open, 1 closed): FINGER_TRAVEL·(1 − gripper).

    The kinematic plant, like the capstone's, closes and opens the fingers within the tick of the
    command; the reference holds still for ``trajectory.gripper_time`` meanwhile.

    >>> finger_opening(0.0).tolist(), finger_opening([1.0, 0.0]).tolist()
    (0.0115, [0.0, 0.0115])
    """
    return FINGER_TRAVEL * (1.0 - np.asarray(gripper, dtype=float))


def gripper_state(opening_m: ArrayLike) -> NDArray[np.float64]:
    """The capstone's gripper state (1 closed, 0 open) of a finger opening (m): closed below half the travel.

    The inverse of :func:`finger_opening` on its two values, and what the 13th column of a scene-6
    CSV holds.

    >>> gripper_state(finger_opening([0.0, 1.0])).tolist(), gripper_state(0.004).tolist()
    ([0.0, 1.0], 1.0)
    """
    return np.where(np.asarray(opening_m, dtype=float) < FINGER_TRAVEL / 2, 1.0, 0.0)


#: Arm joint limits (rad), (lower, upper) per joint. Why each is what it is:
#: θ1, θ5: the youBot's mechanical stops are ±169° and ±165°; kept 0.05 rad inside.
#: θ2 ∈ [−1.9, 1.5]: forward (negative) the upper arm may lean to about 20° below
#:   horizontal — the shoulder axis is 0.246 m up and the upper arm 0.155 m long, so the
#:   elbow stays 0.09 m above the floor; backward it stops short of lying on the chassis.
#: θ3, θ4 ≤ −0.2: at θ3 = 0 the elbow is straight (a singular, fully stretched arm) and
#:   θ4 ≈ 0 folds the wrist back over the elbow; staying below −0.2 keeps the arm bent
#:   one way, away from both the singularity and self-collision (the capstone's advice).
#:   Their lower bounds are the youBot's stops, −2.6 and −1.78.
DEFAULT_JOINT_LIMITS = np.array(
    [
        [-2.9, 2.9],
        [-1.9, 1.5],
        [-2.6, -0.2],
        [-1.78, -0.2],
        [-2.85, 2.85],
    ]
)


@dataclass(frozen=True)
class ChassisGeometry:
    """The mecanum base: half-length l, half-width w and wheel radius r (m)."""

    l: float = HALF_LENGTH_L  # noqa: E741 - the book's name
    w: float = HALF_WIDTH_W
    r: float = WHEEL_RADIUS_R


def chassis_pose(phi: float, x: float, y: float) -> SE3:
    """T_sb: the chassis frame {b} in {s} for chassis configuration (φ, x, y) (rad, m, m)."""
    return planar_pose(x, y, phi, CHASSIS_HEIGHT)


#: Arm geometry read off B_LIST and M_0E (m). Joint 1 turns about z_0 through the origin of {0};
#: joints 2..4 about parallel axes −y (a planar pitch chain); joint 5 about the approach axis z_e.
#: Joint 2 sits ARM_X_OFFSET ahead of joint 1 and SHOULDER_Z_0 above {0}; links follow along z.
ARM_X_OFFSET = float(B_LIST[4, 0])
SHOULDER_Z_0 = float(M_0E[2, 3] + B_LIST[3, 1])
UPPER_ARM = float(B_LIST[3, 2] - B_LIST[3, 1])
FOREARM = float(B_LIST[3, 3] - B_LIST[3, 2])
HAND = float(-B_LIST[3, 3])


def arm_kinematics(cos: Sequence, sin: Sequence) -> tuple[tuple, tuple]:
    """T_0e and the body Jacobian J_arm in closed form, from cos θi and sin θi (i = 1..5).

    Returns (rows, cols): the top three rows of T_0e (4 entries each; m for the last) and the
    five columns of J_arm (6 entries each, (ω, v) in {e}). Only + − × are used, so the entries
    are floats for float inputs and arrays (one per batch member) for array inputs.

    The chain is Rz(θ1)·Trans(a, 0, z2)·Ry(−θ2)·Trans(0, 0, L2)·Ry(−θ3)·Trans(0, 0, L3)·Ry(−θ4)·
    Trans(0, 0, L4)·Rz(θ5), the product of exponentials M e^[B1]θ1···e^[B5]θ5 multiplied out. A
    revolute column is (ω̂, q × ω̂) for axis ω̂ through the point q, both in {e}.

    >>> c, s = [1.0] * 5, [0.0] * 5
    >>> rows, cols = arm_kinematics(c, s)
    >>> [round(r[3], 4) for r in rows]  # at home, as M_0e
    [0.033, 0.0, 0.6546]
    >>> np.allclose(np.array(cols).T, B_LIST)
    True
    """
    c1, c2, c3, c4, c5 = cos
    s1, s2, s3, s4, s5 = sin
    c23, s23 = c2 * c3 - s2 * s3, s2 * c3 + c2 * s3
    c34, s34 = c3 * c4 - s3 * s4, s3 * c4 + c3 * s4
    c234, s234 = c23 * c4 - s23 * s4, s23 * c4 + c23 * s4
    # Wrist point in the arm's vertical plane (x forward of joint 1's axis, z up in {0}).
    x_e = ARM_X_OFFSET - UPPER_ARM * s2 - FOREARM * s23 - HAND * s234
    z_e = SHOULDER_Z_0 + UPPER_ARM * c2 + FOREARM * c23 + HAND * c234
    # Ry(−θ234)·Rz(θ5), then Rz(θ1) in front.
    r0 = (c234 * c5, -c234 * s5, -s234)
    r1 = (s5, c5, 0.0 * c5)
    r2 = (s234 * c5, -s234 * s5, c234)
    rows = (
        (c1 * r0[0] - s1 * r1[0], c1 * r0[1] - s1 * r1[1], c1 * r0[2] - s1 * r1[2], c1 * x_e),
        (s1 * r0[0] + c1 * r1[0], s1 * r0[1] + c1 * r1[1], s1 * r0[2] + c1 * r1[2], s1 * x_e),
        (r2[0], r2[1], r2[2], z_e),
    )
    # Joints 2..4: ω̂ = (−s5, −c5, 0) in {e}; each axis at (c5·X, −s5·X, Z), so q × ω̂ = (Z c5, −Z s5, −X).
    x4, z4 = 0.0 * c5, -HAND + 0.0 * c5
    x3, z3 = -FOREARM * s4, -HAND - FOREARM * c4
    x2, z2 = x3 - UPPER_ARM * s34, z3 - UPPER_ARM * c34
    zero, one = 0.0 * c5, 1.0 + 0.0 * c5
    cols = (
        (c5 * s234, -s5 * s234, c234, x_e * s5, x_e * c5, zero),
        (-s5, -c5, zero, z2 * c5, -z2 * s5, -x2),
        (-s5, -c5, zero, z3 * c5, -z3 * s5, -x3),
        (-s5, -c5, zero, z4 * c5, -z4 * s5, -x4),
        (zero, zero, one, zero, zero, zero),
    )
    return rows, cols


#: The points :func:`arm_joint_points` returns, base to tip.
ARM_POINT_NAMES = ("arm_base", "shoulder", "elbow", "wrist", "end_effector")


def arm_joint_points(thetas: NDArray[np.float64]) -> NDArray[np.float64]:
    """The arm's skeleton in {0} (m), shape (5, 3): the origin of {0} on joint 1's axis, the
    shoulder (joint 2), elbow (joint 3) and wrist (joint 4) axes in the arm's plane, and {e}.

    Consecutive points are the links: ARM_X_OFFSET and SHOULDER_Z_0 up to the shoulder, then
    UPPER_ARM, FOREARM and HAND along the pitch chain of :func:`arm_kinematics`.

    >>> np.round(arm_joint_points(np.zeros(5)), 4)  # straight up at home; the last row is M_0e's p
    array([[0.    , 0.    , 0.    ],
           [0.033 , 0.    , 0.147 ],
           [0.033 , 0.    , 0.302 ],
           [0.033 , 0.    , 0.437 ],
           [0.033 , 0.    , 0.6546]])
    """
    c, s = _trig(np.asarray(thetas, dtype=float))
    s23, c23 = s[1] * c[2] + c[1] * s[2], c[1] * c[2] - s[1] * s[2]
    s234, c234 = s23 * c[3] + c23 * s[3], c23 * c[3] - s23 * s[3]
    reach, height = [0.0, ARM_X_OFFSET], [0.0, SHOULDER_Z_0]  # in the arm's plane: x forward, z up
    for length, sin_pitch, cos_pitch in ((UPPER_ARM, s[1], c[1]), (FOREARM, s23, c23), (HAND, s234, c234)):
        reach.append(reach[-1] - length * sin_pitch)
        height.append(height[-1] + length * cos_pitch)
    return np.array([[c[0] * r, s[0] * r, z] for r, z in zip(reach, height, strict=True)])


def _trig(thetas: NDArray[np.float64]) -> tuple[list[float], list[float]]:
    return [math.cos(t) for t in thetas[:N_ARM]], [math.sin(t) for t in thetas[:N_ARM]]


def arm_fk(thetas: NDArray[np.float64]) -> SE3:
    """T_0e(θ) = M e^[B1]θ1 ··· e^[B5]θ5 (θ in rad), from :func:`arm_kinematics`."""
    rows, _ = arm_kinematics(*_trig(thetas))
    return np.array([*rows, (0.0, 0.0, 0.0, 1.0)])


def arm_jacobian(thetas: NDArray[np.float64]) -> NDArray[np.float64]:
    """J_arm(θ), the 6×5 body Jacobian: column i is Ad(e^−[B_{i+1}]θ_{i+1} ··· e^−[B5]θ5) B_i."""
    _, cols = arm_kinematics(*_trig(thetas))
    return np.array(cols).T


def arm_fk_and_jacobian(thetas: NDArray[np.float64]) -> tuple[SE3, NDArray[np.float64]]:
    """(T_0e, J_arm) with one evaluation of the trigonometry, for the servo loop."""
    rows, cols = arm_kinematics(*_trig(thetas))
    return np.array([*rows, (0.0, 0.0, 0.0, 1.0)]), np.array(cols).T


def end_effector_pose(config: NDArray[np.float64]) -> SE3:
    """X = T_se = T_sb(q) T_b0 T_0e(θ) for a configuration starting (φ, x, y, θ1..θ5)."""
    phi, x, y = config[0], config[1], config[2]
    return chassis_pose(phi, x, y) @ T_B0 @ arm_fk(config[3:8])


def base_jacobian(thetas: NDArray[np.float64], F6: NDArray[np.float64]) -> NDArray[np.float64]:
    """J_base(θ) = [Ad_{T_0e⁻¹ T_b0⁻¹}] F6: wheel speeds to the end-effector twist in {e}."""
    return adjoint(trans_inv(arm_fk(thetas)) @ trans_inv(T_B0)) @ F6


def wrap_angle(a: float) -> float:
    """An angle (rad) wrapped to (−π, π]."""
    return math.atan2(math.sin(a), math.cos(a))


def continuous_heading(wrapped: ArrayLike, start: float) -> NDArray[np.float64]:
    """Per-tick headings (rad) read back from poses, in (−π, π], made continuous again: the chassis
    angle φ as NextState integrates it, which runs past ±π when the robot turns far. Each step is
    taken as the shortest turn (a tick turns far less than π), and the first heading is the one,
    among its 2π multiples, nearest ``start`` (the task's initial φ, which may itself lie outside).

    >>> continuous_heading([3.1, -3.1, -3.0], start=3.0).round(4).tolist()  # across +π
    [3.1, 3.1832, 3.2832]
    >>> continuous_heading([0.1, 0.2], start=2 * math.pi).round(4).tolist()  # a start a turn up
    [6.3832, 6.4832]
    >>> continuous_heading([], start=0.0).tolist()  # nothing read: nothing to anchor
    []
    """
    phi = np.unwrap(np.asarray(wrapped, dtype=float))
    if phi.size == 0:
        return phi
    return phi + 2.0 * math.pi * round((start - phi[0]) / (2.0 * math.pi))


#: Height of the joint-2 (shoulder) axis above the floor (m): chassis + T_b0 + shoulder in {0}.
SHOULDER_HEIGHT = CHASSIS_HEIGHT + T_B0[2, 3] + SHOULDER_Z_0
#: Joint 4 (wrist) axis sits this far behind {e} along −z_e (m): the hand, from B4.
WRIST_OFFSET = HAND
#: Shoulder-to-wrist reach (m): upper arm plus forearm, from B2..B4.
ARM_REACH = UPPER_ARM + FOREARM
#: Heights (m) the wrist point can have: within ARM_REACH of the shoulder axis (:func:`reach_error`).
WRIST_Z_RANGE = (SHOULDER_HEIGHT - ARM_REACH, SHOULDER_HEIGHT + ARM_REACH)


def wrist_height(p_z: ArrayLike, r_33: ArrayLike) -> NDArray[np.float64]:
    """Height (m) of the wrist point of end-effector poses with position z ``p_z`` and rotation entry
    R[2, 2] ``r_33``: WRIST_OFFSET behind {e} along its approach axis z_e (scalars or arrays).

    >>> float(wrist_height(0.5, 0.0)), round(float(wrist_height(0.3, -1.0)) - 0.3, 6) == round(WRIST_OFFSET, 6)
    (0.5, True)
    """
    return np.asarray(p_z, dtype=float) - WRIST_OFFSET * np.asarray(r_33, dtype=float)


def reach_error(T_se: SE3) -> str | None:
    """Why the arm cannot reach end-effector pose T_se, or None if it may.

    The base moves freely on the floor, so only height limits reach: the wrist point
    (WRIST_OFFSET behind {e} along its approach axis z_e) must lie within ARM_REACH of the
    shoulder axis height. This is necessary, not sufficient (joint limits may still bind).

    >>> reach_error(np.array([[1, 0, 0, 1], [0, 1, 0, 0], [0, 0, 1, 1.5], [0, 0, 0, 1.0]]))
    'the wrist would be at z = 1.282 m, the arm reaches z in [-0.044, 0.536] m'
    """
    wrist_z = float(wrist_height(T_se[2, 3], T_se[2, 2]))
    low, high = WRIST_Z_RANGE
    if low <= wrist_z <= high:
        return None
    return f"the wrist would be at z = {wrist_z:.3f} m, the arm reaches z in [{low:.3f}, {high:.3f}] m"
