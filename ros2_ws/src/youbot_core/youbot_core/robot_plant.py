"""The kinematic plant's settings and state: speed limits, grasp tolerances, the world at one tick.

The world advances in :class:`youbot_core.plant_session.PlantSession` (the plant node, ``simulate``
and ``simulate_batch`` alike): NextState through :func:`youbot_core.servo.next_state`, then the
gripper and the cube (:func:`youbot_core.cube.cube_step`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from youbot_core.cube import CubeState, GraspTolerance
from youbot_core.declared_params import param
from youbot_core.model import N_ARM, N_WHEELS
from youbot_core.se3 import SE3


@dataclass(frozen=True)
class PlantConfig:
    """Speed limits of the robot and the grasp tolerances of the cube model."""

    max_arm_speed: float = param(4.0, "arm joint speed limit, rad/s", gt=0.0)
    max_wheel_speed: float = param(20.0, "wheel speed limit, rad/s (about 0.95 m/s of chassis speed)", gt=0.0)
    grasp_closing_axis_m: float = param(0.01, "grasp tolerance along the fingers' closing axis y_e, m", gt=0.0)
    grasp_across_m: float = param(0.015, "grasp tolerance across the finger pads, x_e, m", gt=0.0)
    grasp_approach_m: float = param(0.015, "grasp tolerance along the approach axis z_e, m", gt=0.0)
    grasp_angle_rad: float = param(0.1745, "grasp tolerance on orientation, rad (10 degrees)", gt=0.0)
    engine: str = param(
        "kinematic",
        "what moves the robot and the cube: 'kinematic' (NextState, the cube "
        "attached within the grasp tolerances) or 'mujoco' (MuJoCo velocity servos, the cube held "
        "by contact; youbot_mujoco.plant)",
        choices=["kinematic", "mujoco"],
    )

    @property
    def max_speed(self) -> NDArray[np.float64]:
        """The 9-vector of speed limits in NextState's control order (rad/s)."""
        return np.concatenate([np.full(N_ARM, self.max_arm_speed), np.full(N_WHEELS, self.max_wheel_speed)])

    @property
    def grasp_tolerance(self) -> GraspTolerance:
        """The cube model's tolerances."""
        return GraspTolerance(
            self.grasp_closing_axis_m, self.grasp_across_m, self.grasp_approach_m, self.grasp_angle_rad
        )


@dataclass(frozen=True)
class PlantState:
    """The world at one tick: robot configuration (12), gripper (0 open, 1 closed) and cube.

    ``speed_saturated``: the step that led here clipped a speed.
    """

    config: NDArray[np.float64]
    gripper: float
    cube: CubeState
    speed_saturated: bool = False


def initial_plant_state(config: NDArray[np.float64], gripper: float, tsc_initial: SE3) -> PlantState:
    """The world before the first tick."""
    return PlantState(np.asarray(config, dtype=float).copy(), float(gripper), CubeState(tsc_initial.copy()))
