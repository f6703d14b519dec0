"""Wheel odometry of the mecanum chassis as a stepper that owns its state, as ros2_controllers'
``diff_drive_controller::Odometry`` does: the pose (φ, x, y) in odom and the wheel angles it last saw.

The odometry node wraps one (``/joint_states`` in, ``/odom`` out) and the batch cell steps one per
tick, so the dead reckoning of both is this class. Each update integrates the wheel-angle
increments since the previous one through :func:`youbot_core.mecanum.odometry_step` (the exact arc,
MR eq. 13.35, with its small-rotation branch); the first update only sets the wheel reference.

>>> odom = WheelOdometry((0.0, 0.0, 0.0))
>>> odom.update(np.zeros(4))  # the first angles: the reference, no motion
array([0., 0., 0.])
>>> np.round(odom.update(np.full(4, 1.0)), 6)  # every wheel 1 rad forward: r = 0.0475 m ahead
array([0.    , 0.0475, 0.    ])
>>> round(odom.travelled_m, 6)
0.0475

Its uncertainty (:class:`OdometryUncertainty`, ``/odom``'s covariance) grows with the distance travelled
and the angle turned, as dead reckoning's does, and with the wheels' slip model.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from youbot_core.declared_params import param
from youbot_core.mecanum import odometry_step
from youbot_core.model import N_WHEELS, ChassisGeometry

#: The variance given to the axes the floor fixes (z, roll, pitch): m^2, rad^2.
FLOOR_VARIANCE = 1e-9


@dataclass(frozen=True)
class OdometryUncertainty:
    """How uncertain the dead reckoning is (``odometry.*`` parameters of odometry_node), for ``/odom``'s covariance.

    Two sources, both growing with the motion since the start (``d``: path length, m; ``θ``: angle turned, rad):

    - random wheel error (encoder quantisation, uneven floor), a random walk: variance ``k·d`` (x, y) and
      ``k_φ·θ`` (yaw);
    - slip, the wheels' slip model: a fraction ``s`` of the wheel travel may be lost, a systematic error that
      grows linearly, so its variance is ``(s·d)^2`` and ``(s·θ)^2``.

    Var(x) = Var(y) = σ0² + k·d + (s·d)²,  Var(φ) = σ0φ² + k_φ·θ + (s·θ)²; the twist's variance is
    σv² + (s·|v|)² per axis (the slipping part of a speed is as uncertain as the speed).
    """

    initial_xy_variance: float = param(1e-6, "variance of x and y at the start, m^2 (1 mm)", ge=0.0)
    initial_yaw_variance: float = param(1e-6, "variance of the heading at the start, rad^2", ge=0.0)
    xy_variance_per_m: float = param(1e-4, "random-walk growth of Var(x), Var(y) per metre travelled, m^2/m", ge=0.0)
    yaw_variance_per_rad: float = param(1e-4, "random-walk growth of Var(phi) per radian turned, rad^2/rad", ge=0.0)
    slip: float = param(
        0.02, "the wheels' slip model: fraction of the wheel travel that may be lost to slip, 0..1", ge=0.0, lt=1.0
    )
    twist_variance: float = param(1e-4, "variance of each body-twist axis without slip, (m/s)^2 or (rad/s)^2", ge=0.0)

    def pose_variance(self, travelled_m: float, turned_rad: float) -> tuple[float, ...]:
        """Diagonal of the pose covariance (x, y, z, roll, pitch, yaw), m^2 and rad^2.

        >>> u = OdometryUncertainty(initial_xy_variance=0.0, xy_variance_per_m=1e-4, slip=0.01)
        >>> [round(v, 12) for v in u.pose_variance(2.0, 0.0)[:2]]  # 1e-4·2 + (0.01·2)^2
        [0.0006, 0.0006]
        >>> u.pose_variance(0.0, 0.0)[5] == u.initial_yaw_variance
        True
        """
        xy = self.initial_xy_variance + self.xy_variance_per_m * travelled_m + (self.slip * travelled_m) ** 2
        yaw = self.initial_yaw_variance + self.yaw_variance_per_rad * turned_rad + (self.slip * turned_rad) ** 2
        return (xy, xy, FLOOR_VARIANCE, FLOOR_VARIANCE, FLOOR_VARIANCE, yaw)

    def twist_variance_of(self, planar_twist: Sequence[float]) -> tuple[float, ...]:
        """Diagonal of the twist covariance (vx, vy, vz, ωx, ωy, ωz) for the body twist (ω, vx, vy).

        >>> OdometryUncertainty(twist_variance=0.0, slip=0.1).twist_variance_of((0.0, 1.0, 0.0))[:2]
        (0.010000000000000002, 0.0)
        """
        w, vx, vy = (float(v) for v in planar_twist)
        base, s2 = self.twist_variance, self.slip**2
        return (
            base + s2 * vx * vx,
            base + s2 * vy * vy,
            FLOOR_VARIANCE,
            FLOOR_VARIANCE,
            FLOOR_VARIANCE,
            base + s2 * w * w,
        )


class WheelOdometry:
    """Dead reckoning from wheel angles: :attr:`pose` (φ rad, x m, y m) and the last wheel angles (rad)."""

    def __init__(self, pose: Sequence[float], geom: ChassisGeometry = ChassisGeometry()) -> None:
        self.geom = geom
        self.pose: NDArray[np.float64] = np.asarray(pose, dtype=float).copy()
        #: The wheel angles of the last update (rad, NextState's wheel order), None before the first.
        self.wheels: NDArray[np.float64] | None = None
        #: Path length of the chassis' origin since the start (m), the sum of each update's chord.
        self.travelled_m = 0.0
        #: Angle turned since the start (rad), the sum of each update's |Δφ|.
        self.turned_rad = 0.0

    def update(self, wheel_angles: NDArray[np.float64]) -> NDArray[np.float64]:
        """Integrate the turning since the last update; returns the new pose (a copy of :attr:`pose`)."""
        wheels = np.asarray(wheel_angles, dtype=float)
        if wheels.shape != (N_WHEELS,):
            raise ValueError(f"odometry needs {N_WHEELS} wheel angles, got shape {wheels.shape}")
        if self.wheels is not None:
            before = self.pose
            self.pose = odometry_step(before, wheels - self.wheels, self.geom)
            self.travelled_m += math.hypot(self.pose[1] - before[1], self.pose[2] - before[2])
            self.turned_rad += abs(float(self.pose[0] - before[0]))
        self.wheels = wheels.copy()
        return self.pose.copy()

    def reset(self, pose: Sequence[float]) -> None:
        """Start again at ``pose``; the next update sets the wheel reference anew."""
        self.pose = np.asarray(pose, dtype=float).copy()
        self.wheels = None
        self.travelled_m = 0.0
        self.turned_rad = 0.0
