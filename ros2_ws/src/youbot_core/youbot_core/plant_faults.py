"""Fault injection on the robot plant: wheel slip, joint-velocity noise, dropped state messages.

Pure numpy, no ROS: :class:`youbot_core.plant_session.PlantSession` applies these to the controls
it receives before NextState, and to the states the plant node publishes. Every fault is
off by default (all levels 0), and every random draw comes from one seeded generator,
so a faulty lockstep run is as repeatable as a clean one.

- **Wheel slip** s: the wheels turn as commanded (the encoders report every radian),
  but the chassis moves only by (1 − s) of that motion. Wheel odometry therefore
  over-estimates the motion and drifts from the ground truth.
- **Joint-velocity noise** σ: each joint (arm and wheels) moves at its commanded speed
  plus Gaussian noise of standard deviation σ rad/s. An all-zero command (a hold) is
  applied exactly: a holding robot has its brakes on.
- **State drop rate** p: each tick's joint state is lost with probability p (not
  published). Only in realtime mode: lockstep waits for every state, so a drop would
  stop the loop by design.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from youbot_core.declared_params import param
from youbot_core.model import N_ARM


@dataclass(frozen=True)
class PlantFaults:
    """Fault levels of the plant (all off by default)."""

    wheel_slip: float = param(0.0, "fraction of the commanded wheel motion lost to slip, 0..1", ge=0.0, lt=1.0)
    joint_velocity_noise: float = param(0.0, "std of Gaussian noise on every joint speed, rad/s", ge=0.0)
    state_drop_rate: float = param(0.0, "fraction of joint_states not published (realtime only), 0..1", ge=0.0, lt=1.0)
    seed: int = param(0, "seed of the fault generator (the same seed gives the same faults)", ge=0)

    @property
    def active(self) -> bool:
        """Whether any fault is injected."""
        return self.wheel_slip > 0.0 or self.joint_velocity_noise > 0.0 or self.state_drop_rate > 0.0


@dataclass(frozen=True)
class FaultyControls:
    """What one tick's faults make of the commanded controls (NextState order: 5 arm, 4 wheels, rad/s)."""

    #: What the world integrates: noisy arm speeds, noisy wheel speeds scaled by (1 − slip).
    applied: NDArray[np.float64]
    #: Wheel speeds the encoders see beyond ``applied`` (the slipping part), rad/s.
    encoder_extra: NDArray[np.float64]


def fault_generator(faults: PlantFaults) -> np.random.Generator:
    """The one generator every draw of a run comes from."""
    return np.random.default_rng(faults.seed)


def apply_faults(
    controls: NDArray[np.float64],
    faults: PlantFaults,
    rng: np.random.Generator,
    max_speed: NDArray[np.float64] | None = None,
) -> FaultyControls:
    """The controls the world applies and the extra wheel turning the encoders report.

    ``max_speed`` (rad/s, NextState order): the wheels cannot turn faster than their limit,
    so the slipping part the encoders see is taken from the clipped speeds.

    With no faults the controls pass through unchanged and nothing is drawn:

    >>> c = np.arange(9.0)
    >>> out = apply_faults(c, PlantFaults(), fault_generator(PlantFaults()))
    >>> bool(np.array_equal(out.applied, c)), out.encoder_extra.tolist()
    (True, [0.0, 0.0, 0.0, 0.0])

    Slip 0.25 moves the chassis by three quarters of the wheel motion; the encoders still see all of it:

    >>> speeds = np.array([0, 0, 0, 0, 0, 4.0, 4.0, 4.0, 4.0])
    >>> out = apply_faults(speeds, PlantFaults(wheel_slip=0.25), np.random.default_rng(0))
    >>> out.applied[N_ARM:].tolist(), out.encoder_extra.tolist()
    ([3.0, 3.0, 3.0, 3.0], [1.0, 1.0, 1.0, 1.0])
    """
    controls = np.asarray(controls, dtype=float)
    turning = controls.copy()
    if faults.joint_velocity_noise > 0.0 and np.any(controls != 0.0):
        turning = turning + rng.normal(0.0, faults.joint_velocity_noise, size=controls.shape)
    applied = turning.copy()
    applied[N_ARM:] *= 1.0 - faults.wheel_slip
    wheels = turning[N_ARM:] if max_speed is None else np.clip(turning, -max_speed, max_speed)[N_ARM:]
    return FaultyControls(applied, wheels * faults.wheel_slip)


def drop_state(faults: PlantFaults, rng: np.random.Generator) -> bool:
    """Whether this tick's joint state is lost (one draw per tick, only when a drop rate is set)."""
    return faults.state_drop_rate > 0.0 and bool(rng.random() < faults.state_drop_rate)
