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
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from youbot_core.mecanum import odometry_step
from youbot_core.model import N_WHEELS, ChassisGeometry


class WheelOdometry:
    """Dead reckoning from wheel angles: :attr:`pose` (φ rad, x m, y m) and the last wheel angles (rad)."""

    def __init__(self, pose: Sequence[float], geom: ChassisGeometry = ChassisGeometry()) -> None:
        self.geom = geom
        self.pose: NDArray[np.float64] = np.asarray(pose, dtype=float).copy()
        #: The wheel angles of the last update (rad, NextState's wheel order), None before the first.
        self.wheels: NDArray[np.float64] | None = None
        #: Path length of the chassis' origin since the start (m), the sum of each update's chord.
        self.travelled_m = 0.0

    def update(self, wheel_angles: NDArray[np.float64]) -> NDArray[np.float64]:
        """Integrate the turning since the last update; returns the new pose (a copy of :attr:`pose`)."""
        wheels = np.asarray(wheel_angles, dtype=float)
        if wheels.shape != (N_WHEELS,):
            raise ValueError(f"odometry needs {N_WHEELS} wheel angles, got shape {wheels.shape}")
        if self.wheels is not None:
            before = self.pose
            self.pose = odometry_step(before, wheels - self.wheels, self.geom)
            self.travelled_m += math.hypot(self.pose[1] - before[1], self.pose[2] - before[2])
        self.wheels = wheels.copy()
        return self.pose.copy()

    def reset(self, pose: Sequence[float]) -> None:
        """Start again at ``pose``; the next update sets the wheel reference anew."""
        self.pose = np.asarray(pose, dtype=float).copy()
        self.wheels = None
        self.travelled_m = 0.0
