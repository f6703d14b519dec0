"""Four-mecanum-wheel kinematics and exact odometry (Modern Robotics §13.2 and eq. 13.35).

Wheel numbering: 1 front-left, 2 front-right, 3 rear-right, 4 rear-left. The planar
body twist is V_b = (ω_bz, v_bx, v_by) in rad/s and m/s.

>>> u = wheel_speeds([0.0, 1.0, 0.0])  # drive forward at 1 m/s
>>> np.round(u, 3)
array([21.053, 21.053, 21.053, 21.053])
>>> np.allclose(body_twist(u), [0.0, 1.0, 0.0])
True
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from youbot_core.model import ChassisGeometry

#: Below this |Δφ_b| (rad) per step, odometry uses the first-order branch, where the exact arc
#: divides by Δφ_b ≈ 0. The terms it leaves out are O(Δφ_b²·v) ≤ 1e-18·v: below double precision.
SMALL_ROTATION = 1e-9


def f_matrix(geom: ChassisGeometry = ChassisGeometry()) -> NDArray[np.float64]:
    """F (3×4) with V_b = F u: the pseudoinverse of H(0) for the youBot's mecanum layout."""
    k = 1.0 / (geom.l + geom.w)
    return (geom.r / 4.0) * np.array([[-k, k, k, -k], [1.0, 1.0, 1.0, 1.0], [-1.0, 1.0, -1.0, 1.0]])


def h0_matrix(geom: ChassisGeometry = ChassisGeometry()) -> NDArray[np.float64]:
    """H(0) (4×3) with u = H(0) V_b (MR eq. 13.33); F is its pseudoinverse."""
    lw = geom.l + geom.w
    return (1.0 / geom.r) * np.array([[-lw, 1.0, -1.0], [lw, 1.0, 1.0], [lw, 1.0, -1.0], [-lw, 1.0, 1.0]])


def f6_matrix(geom: ChassisGeometry = ChassisGeometry()) -> NDArray[np.float64]:
    """F6 (6×4): F embedded in a 6-vector twist (0, 0, ω_bz, v_bx, v_by, 0)."""
    F6 = np.zeros((6, 4))
    F6[2:5, :] = f_matrix(geom)
    return F6


def body_twist(u: NDArray[np.float64], geom: ChassisGeometry = ChassisGeometry()) -> NDArray[np.float64]:
    """V_b = F u: the planar body twist (rad/s, m/s, m/s) of wheel speeds u (rad/s)."""
    return f_matrix(geom) @ np.asarray(u, dtype=float)


def wheel_speeds(twist: NDArray[np.float64], geom: ChassisGeometry = ChassisGeometry()) -> NDArray[np.float64]:
    """u = H(0) V_b: the wheel speeds (rad/s) that realise a planar body twist."""
    return h0_matrix(geom) @ np.asarray(twist, dtype=float)


def body_displacement(dq_twist: NDArray[np.float64]) -> NDArray[np.float64]:
    """Δq_b = (Δφ_b, Δx_b, Δy_b) in {b} after following V_b·Δt = (ω, vx, vy) for unit time.

    Exact arc (MR eq. 13.35), Δx_b = (vx sin ω − vy (1 − cos ω))/ω, Δy_b = (vy sin ω + vx (1 − cos ω))/ω,
    with 1 − cos ω written 2 sin²(ω/2): the textbook form cancels to 0 for small ω (1 − cos 1e-9 is
    0 in double precision) and loses the vx·ω/2 term. Below SMALL_ROTATION an explicit branch,
    the first-order expansion (ω, vx − vy·ω/2, vy + vx·ω/2), avoids dividing by ω ≈ 0; at ω = 0
    it is a straight line.

    >>> body_displacement(np.array([0.0, 0.1, 0.0]))
    array([0. , 0.1, 0. ])
    >>> np.round(body_displacement(np.array([np.pi / 2, 1.0, 0.0])), 4)  # quarter circle
    array([1.5708, 0.6366, 0.6366])
    """
    w, vx, vy = (float(v) for v in dq_twist)
    if abs(w) < SMALL_ROTATION:
        return np.array([w, vx - 0.5 * vy * w, vy + 0.5 * vx * w])
    s, h = math.sin(w), math.sin(0.5 * w)
    versine = 2.0 * h * h  # 1 − cos ω
    return np.array([w, (vx * s - vy * versine) / w, (vy * s + vx * versine) / w])


def odometry_step(
    q: NDArray[np.float64], delta_wheels: NDArray[np.float64], geom: ChassisGeometry = ChassisGeometry()
) -> NDArray[np.float64]:
    """q_{k+1} = q_k + Δq: the chassis (φ, x, y) after the wheels turn by Δθ (rad).

    Δq_b from :func:`body_displacement` of F Δθ, rotated into {s} by φ_k.

    >>> np.round(odometry_step(np.zeros(3), np.full(4, 1.0)), 6)  # every wheel 1 rad forward
    array([0.    , 0.0475, 0.    ])
    """
    dqb = body_displacement(f_matrix(geom) @ np.asarray(delta_wheels, dtype=float))
    phi = float(q[0])
    c, s = math.cos(phi), math.sin(phi)
    return np.array([q[0] + dqb[0], q[1] + c * dqb[1] - s * dqb[2], q[2] + s * dqb[1] + c * dqb[2]])
