"""NextState: one first-order Euler step of the youBot kinematic plant.

Arm joints and wheel angles integrate their (clipped) speeds; the chassis moves by
exact mecanum odometry of the wheel increments.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from youbot_core.errors import InputError
from youbot_core.mecanum import odometry_step
from youbot_core.model import CONFIG_LEN, CONTROLS_LEN, N_ARM, ChassisGeometry
from youbot_core.validate import finite_vector, positive

Config = NDArray[np.float64]  #: shape (12,): φ, x, y, θ1..θ5, w1..w4 (rad, m, m, rad ×9)
Controls = NDArray[np.float64]  #: shape (9,): θ̇1..θ̇5, u1..u4 (rad/s)


def speed_limits(max_speed: ArrayLike) -> NDArray[np.float64]:
    """A 9-vector of positive speed limits (rad/s) from a scalar or a 9-vector."""
    limits = np.asarray(max_speed, dtype=float)
    if limits.ndim == 0:
        limits = np.full(CONTROLS_LEN, float(limits))
    limits = finite_vector(limits, CONTROLS_LEN, "max_speed")
    if np.any(limits <= 0.0):
        raise InputError(f"max_speed must be > 0 rad/s, got {limits.tolist()}")
    return limits


#: A speed counts as saturated only beyond its limit by more than round-off, relative. The law's
#: posture task is scaled to end exactly on a limit (``control.posture_scale``), and the graph's plant
#: gets the wheel speeds back from the Twist as H(0)·F·u, a few ulps off u: without this margin one
#: tick is "saturated" in the graph and not in youbot-sim (found on the aggressive-gains graph test,
#: tests/youbot_bringup/test_inprocess.py). The clip itself is exact, margin or not. The compiled kernel
#: gets it in its plant vector (``kernel.P_SATURATION_RTOL``), packed from here.
SATURATION_RTOL = 1e-12


def saturated(controls: ArrayLike, max_speed: ArrayLike) -> bool:
    """Whether the clip to ±max_speed changes some speed by more than round-off (:data:`SATURATION_RTOL`).

    >>> saturated([0, 0, 0, 0, 0, 20.0 + 1.8e-14, 0, 0, 0], 20.0), saturated([0, 0, 0, 0, 0, 20.001, 0, 0, 0], 20.0)
    (False, True)
    """
    limits = speed_limits(max_speed)
    return bool(np.any(np.abs(finite_vector(controls, CONTROLS_LEN, "controls")) > limits * (1.0 + SATURATION_RTOL)))


def clip_controls(controls: ArrayLike, max_speed: ArrayLike) -> Controls:
    """Controls clipped to ±max_speed, component by component."""
    limits = speed_limits(max_speed)
    return np.clip(finite_vector(controls, CONTROLS_LEN, "controls"), -limits, limits)


def next_state(
    config: ArrayLike,
    controls: ArrayLike,
    dt: float,
    max_speed: ArrayLike,
    geom: ChassisGeometry = ChassisGeometry(),
) -> Config:
    """The configuration after ``dt`` seconds of ``controls``, clipped to ±``max_speed``.

    ``config`` (12) is (φ, x, y, θ1..θ5, w1..w4); ``controls`` (9) is (θ̇1..θ̇5, u1..u4).
    The capstone's published check: 100 steps of u = (10, 10, 10, 10) from zero give x = 0.475 m.

    >>> q = np.zeros(12)
    >>> for _ in range(100):
    ...     q = next_state(q, [0, 0, 0, 0, 0, 10, 10, 10, 10], 0.01, 20.0)
    >>> round(float(q[1]), 6)
    0.475
    """
    q = finite_vector(config, CONFIG_LEN, "config")
    speeds = clip_controls(controls, max_speed)
    dt = positive(dt, "dt")
    delta_wheels = speeds[N_ARM:] * dt
    out = np.empty(CONFIG_LEN)
    out[:3] = odometry_step(q[:3], delta_wheels, geom)
    out[3 : 3 + N_ARM] = q[3 : 3 + N_ARM] + speeds[:N_ARM] * dt
    out[3 + N_ARM :] = q[3 + N_ARM :] + delta_wheels
    return out
