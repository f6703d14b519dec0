"""The pick-and-place task: where the cube starts and goes, how it is grasped, where the robot starts."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from youbot_core.declared_params import param
from youbot_core.errors import InputError
from youbot_core.se3 import SE3, as_se3, planar_pose, rot_y, row_to_se3, rp_to_trans

#: Edge of the cube (m); its frame {c} is at its centre.
CUBE_SIZE = 0.05


@dataclass(frozen=True)
class Task:
    """A pick-and-place task: from the floor to the floor, or onto a raised surface (a cell's platform).

    Cube poses are (x m, y m, yaw rad) on their surface; the cube's centre is CUBE_SIZE/2 above it
    (the floor at the start; ``goal_surface_height_m`` at the goal).
    The grasp and standoff are the end-effector in the cube frame: rotated by
    ``grasp_pitch`` about the cube's y axis (3π/4: fingers tilted 45° from vertical,
    approaching along +x_c), the standoff ``standoff_height`` above the grasp.
    """

    cube_initial: tuple = param([1.0, 0.0, 0.0], "cube start on the floor: x (m), y (m), yaw (rad)", length=3)
    cube_goal: tuple = param([0.0, -1.0, -math.pi / 2], "cube goal on the floor: x (m), y (m), yaw (rad)", length=3)
    initial_config: tuple = param(
        [0.3, -0.3, 0.2, 0.0, -0.2, -0.6, -1.4, 0.0], "robot start: phi (rad), x, y (m), theta1..theta5 (rad)", length=8
    )
    reference_initial: tuple = param(
        [0.0, 0.0, 1.0, 0.0, 1.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0, 0.5],
        "T_se at the start of the reference: r11..r33, px, py, pz (m)",
        length=12,
    )
    goal_surface_height_m: float = param(
        0.0,
        "height of the surface the cube is placed on at its goal, m (0: the floor; a cell task's is the "
        "lift platform's top at working height, youbot_cell.config)",
        ge=0.0,
        le=2.0,
    )
    grasp_pitch: float = param(
        3 * math.pi / 4, "end-effector pitch about the cube's y axis at grasp, rad", ge=0.0, le=math.pi
    )
    grasp_depth: float = param(0.0, "grasp point below the cube centre along z_c, m", ge=-0.025, le=0.025)
    standoff_height: float = param(0.1, "standoff above the grasp point, m", gt=0.0, le=0.5)
    place_tolerance_m: float = param(0.01, "success: cube within this distance of its goal, m", gt=0.0)
    place_tolerance_rad: float = param(0.0349, "success: cube yaw within this of its goal, rad (2 degrees)", gt=0.0)

    def __post_init__(self) -> None:
        as_se3(row_to_se3(np.asarray(self.reference_initial)), "task.reference_initial")
        for name in ("cube_initial", "cube_goal"):
            if len(getattr(self, name)) != 3:
                raise InputError(f"parameter 'task.{name}' must have exactly 3 values (x, y, yaw)")

    def tsc_initial(self) -> SE3:
        """T_sc,initial."""
        x, y, yaw = self.cube_initial
        return planar_pose(x, y, yaw, CUBE_SIZE / 2)

    def tsc_final(self) -> SE3:
        """T_sc,final: on the goal surface (the floor unless ``goal_surface_height_m`` says otherwise)."""
        x, y, yaw = self.cube_goal
        return planar_pose(x, y, yaw, self.goal_surface_height_m + CUBE_SIZE / 2)

    def tce_grasp(self) -> SE3:
        """T_ce,grasp."""
        return rp_to_trans(rot_y(self.grasp_pitch), np.array([0.0, 0.0, -self.grasp_depth]))

    def tce_standoff(self) -> SE3:
        """T_ce,standoff: the grasp lifted by standoff_height along z_c."""
        return rp_to_trans(rot_y(self.grasp_pitch), np.array([0.0, 0.0, self.standoff_height - self.grasp_depth]))

    def tse_initial(self) -> SE3:
        """T_se at the start of the reference."""
        return row_to_se3(np.asarray(self.reference_initial))

    def poses(self) -> tuple[SE3, SE3, SE3, SE3, SE3]:
        """The five poses a reference is planned from, in TrajectoryGenerator's argument order:
        T_se,initial, T_sc,initial, T_sc,final, T_ce,grasp, T_ce,standoff."""
        return self.tse_initial(), self.tsc_initial(), self.tsc_final(), self.tce_grasp(), self.tce_standoff()

    def initial_robot_config(self) -> np.ndarray:
        """The 12-vector (φ, x, y, θ1..θ5, w1..w4) the robot starts at, wheels at zero."""
        return np.concatenate([np.asarray(self.initial_config, dtype=float), np.zeros(4)])


#: random_task's ranges: cube start and goal anywhere in a square of this half-width (m) about the
#: origin, any yaw; the robot within ROBOT_START_M (m) of the origin, any heading, arm in a folded start.
RANDOM_SQUARE_HALF_M = 2.0
ROBOT_START_M = 0.5


def random_task(rng: np.random.Generator) -> dict:
    """``task.*`` overrides for one task nobody tuned for, drawn from ``rng`` (the one generator of
    random tasks: ``tests/youbot_core/test_redundancy.py`` and benchmarks B7 and B8 use it).

    Cube start and goal uniform in the 4 m square, yaw uniform in [−π, π); the robot's heading
    uniform over the circle, its position within ±0.5 m, θ1 = θ5 = 0 and θ2..θ4 in a folded range.

    >>> t = random_task(np.random.default_rng(0))
    >>> sorted(t), len(t["initial_config"]), all(abs(v) <= 2.0 for v in t["cube_goal"][:2])
    (['cube_goal', 'cube_initial', 'initial_config'], 8, True)
    """
    h, r = RANDOM_SQUARE_HALF_M, ROBOT_START_M
    cube_initial = [float(rng.uniform(-h, h)), float(rng.uniform(-h, h)), float(rng.uniform(-math.pi, math.pi))]
    cube_goal = [float(rng.uniform(-h, h)), float(rng.uniform(-h, h)), float(rng.uniform(-math.pi, math.pi))]
    start = [
        float(rng.uniform(-math.pi, math.pi)),
        float(rng.uniform(-r, r)),
        float(rng.uniform(-r, r)),
        0.0,
        float(rng.uniform(-0.5, 0.3)),
        float(rng.uniform(-1.2, -0.3)),
        float(rng.uniform(-1.5, -0.5)),
        0.0,
    ]
    return {"cube_initial": cube_initial, "cube_goal": cube_goal, "initial_config": start}
