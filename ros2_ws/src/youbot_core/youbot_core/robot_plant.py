"""The kinematic plant: NextState for the robot, plus the gripper and the cube.

The batch simulator and the ROS plant node both advance the world through
:func:`plant_step`, so the two cannot disagree.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray

from youbot_core.cube import CubeState, GraspTolerance, cube_step
from youbot_core.model import N_ARM, N_WHEELS, end_effector_pose
from youbot_core.next_state import next_state
from youbot_core.declared_params import param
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

    @property
    def max_speed(self) -> NDArray[np.float64]:
        """The 9-vector of speed limits in NextState's control order (rad/s)."""
        return np.concatenate([np.full(N_ARM, self.max_arm_speed), np.full(N_WHEELS, self.max_wheel_speed)])

    @property
    def grasp_tolerance(self) -> GraspTolerance:
        """The cube model's tolerances."""
        return GraspTolerance(self.grasp_closing_axis_m, self.grasp_across_m, self.grasp_approach_m, self.grasp_angle_rad)


@dataclass(frozen=True)
class PlantState:
    """The world at one tick: robot configuration (12), gripper (0 open, 1 closed) and cube."""

    config: NDArray[np.float64]
    gripper: float
    cube: CubeState
    speed_saturated: bool = False


def initial_plant_state(config: NDArray[np.float64], gripper: float, tsc_initial: SE3) -> PlantState:
    """The world before the first tick."""
    return PlantState(np.asarray(config, dtype=float).copy(), float(gripper), CubeState(tsc_initial.copy()))


def plant_step(
    state: PlantState,
    controls: NDArray[np.float64],
    gripper_cmd: float,
    dt: float,
    cfg: PlantConfig,
    tce_grasp: SE3,
) -> PlantState:
    """Advance the world by dt: NextState with speed limits, then the gripper and the cube."""
    limits = cfg.max_speed
    saturated = bool(np.any(np.abs(controls) > limits))
    config = next_state(state.config, controls, dt, limits)
    cube = cube_step(state.cube, end_effector_pose(config), state.gripper, gripper_cmd, tce_grasp, cfg.grasp_tolerance)
    return replace(state, config=config, gripper=float(gripper_cmd), cube=cube, speed_saturated=saturated)
