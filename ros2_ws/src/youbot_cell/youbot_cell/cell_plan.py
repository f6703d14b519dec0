"""The cell's reference: the pick-and-place through a waiting pose outside the lift zone, gated by the permit.

In a cell the cube goes onto the lift's platform (:meth:`youbot_core.cell_config.CellConfig.goal_height_m`),
and the reference has ten segments, :data:`CELL_SEGMENTS`. The capstone's "carry" is split at the
*waiting pose*: the place standoff moved horizontally away from the lift's axis, towards the
cube's start, until the end effector is ``cell.wait_clearance_m`` outside the zone's wall, at the
same height and orientation. "approach" runs from it into the zone, and after "retreat" the
reference "leave"s back to it, out of the zone.

The **gate** is the first row of "approach". The reference advances one row per tick
(:func:`next_row`), except that it stays on the gate until the permit is given, and stays where
it is while the robot is held: so the wait is a whole number of ticks, decided by the previous
tick's supervisor outputs, and repeats exactly in lockstep.

>>> next_row(5, gate=5, last=9, permit=False, hold=False), next_row(5, gate=5, last=9, permit=True, hold=False)
(5, 6)
>>> next_row(7, gate=5, last=9, permit=False, hold=True), next_row(9, gate=5, last=9, permit=True, hold=False)
(7, 9)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from youbot_core.cell_config import CellConfig
from youbot_core.errors import ConfigError
from youbot_core.se3 import SE3
from youbot_core.task import Task
from youbot_core.trajectory import TrajectoryOptions, TrajectoryPlan, check_reach, key_poses, plan_through
from youbot_cell.cell_inputs import lift_zone, robot_outline
from youbot_cell.supervisor import Outputs
from youbot_cell.zone import clearance

CELL_SEGMENTS = ("standoff", "grasp", "close", "lift", "carry", "approach", "place", "open", "retreat", "leave")
#: Gripper state (0 open, 1 closed) held during each cell segment.
CELL_GRIPPER = (0, 0, 1, 1, 1, 1, 1, 0, 0, 0)
#: The segment whose first row waits for the permit.
GATE_SEGMENT = "approach"


def cell_task(task: Task, cell: CellConfig) -> Task:
    """The task with its goal on the platform at working height (the cell owns that height).

    ConfigError when the task does not fit the cell: the goal must be on the platform, and the cube's
    start and the robot's start outside the lift zone (the robot enters it only with the permit).
    """
    goal_x, goal_y = float(task.cube_goal[0]), float(task.cube_goal[1])
    if not cell.on_platform(goal_x, goal_y):
        raise ConfigError(f"parameter 'task.cube_goal' = ({goal_x:g}, {goal_y:g}) is not on the lift's platform: in a "
                          f"cell it must be within cell.platform_half_size_m = {cell.platform_half_size_m:g} m of "
                          f"cell.lift_xy = {tuple(cell.lift_xy)}")
    zone = lift_zone(cell)
    start_x, start_y = float(task.cube_initial[0]), float(task.cube_initial[1])
    if math.hypot(start_x - zone.axis_xy[0], start_y - zone.axis_xy[1]) <= zone.radius_m:
        raise ConfigError(f"parameter 'task.cube_initial' = ({start_x:g}, {start_y:g}) is inside the lift zone "
                          f"(cell.zone_radius_m = {cell.zone_radius_m:g} m about cell.lift_xy): the pick must be "
                          "outside it")
    if not clearance(task.initial_robot_config(), zone, robot_outline(cell)).outside:
        raise ConfigError("parameter 'task.initial_config' puts the robot inside the lift zone: a cell starts with "
                          "the robot outside it")
    surface = cell.platform_height_m(cell.working_height_m)
    if task.goal_surface_height_m not in (0.0, surface):
        raise ConfigError(f"parameter 'task.goal_surface_height_m' = {task.goal_surface_height_m} contradicts the "
                          f"cell: its platform's top is at {surface:g} m (cell.platform_height_at_home_m + "
                          "cell.working_height_m); leave it at 0 in a cell")
    return replace(task, goal_surface_height_m=surface)


def waiting_pose(task: Task, cell: CellConfig) -> SE3:
    """The place standoff moved horizontally, away from the lift's axis towards the cube's start, to
    ``zone_radius_m + wait_clearance_m`` from the axis (m); same height and orientation.

    >>> c = CellConfig(lift_xy=[1.5, 0.0], zone_radius_m=0.45, wait_clearance_m=0.3)
    >>> t = cell_task(Task(cube_initial=[0.0, 0.0, 0.0], cube_goal=[1.5, 0.0, 0.0], initial_config=[0.0] * 8), c)
    >>> [round(float(v), 3) for v in waiting_pose(t, c)[:2, 3]]
    [0.75, 0.0]
    """
    standoff = task.tsc_final() @ task.tce_standoff()
    axis = np.asarray(cell.lift_xy, dtype=float)
    toward = np.asarray(task.cube_initial[:2], dtype=float) - axis
    norm = float(np.hypot(*toward))
    direction = toward / norm if norm > 1e-9 else np.array([-1.0, 0.0])  # a pick on the axis: wait on -x
    pose = standoff.copy()
    pose[:2, 3] = axis + direction * (cell.zone_radius_m + cell.wait_clearance_m)
    return pose


@dataclass(frozen=True)
class CellPlan:
    """The cell's reference (:data:`CELL_SEGMENTS`) and the row of its gate."""

    plan: TrajectoryPlan
    gate: int

    def following(self, row: int, given: Outputs) -> int:
        """The row after ``row`` (:func:`next_row`) on the supervisor's outputs the consumers act on."""
        return next_row(row, gate=self.gate, last=self.last, permit=given.permit, hold=given.robot_hold)

    @property
    def last(self) -> int:
        """The last row: the reference stays on it once there."""
        return len(self.plan.rows) - 1


def cell_plan(task: Task, cell: CellConfig, k: int, options: TrajectoryOptions) -> CellPlan:
    """Plan the cell's ten segments for ``task`` (already :func:`cell_task`'s) at ``k`` rows per 0.01 s."""
    if not math.isclose(task.goal_surface_height_m, cell.platform_height_m(cell.working_height_m)):
        task = cell_task(task, cell)
    pick = key_poses(*task.poses())
    wait = waiting_pose(task, cell)
    check_reach(pick)
    poses = (*pick[:5], wait, *pick[5:], wait)
    plan = plan_through(poses, CELL_SEGMENTS, CELL_GRIPPER, k, options)
    return CellPlan(plan, plan.segment_start_tick(GATE_SEGMENT))


def next_row(row: int, *, gate: int, last: int, permit: bool, hold: bool) -> int:
    """The reference row of the next tick: one on, except on the gate without the permit, at the
    end, or while the robot is held."""
    if hold or row >= last or (row == gate and not permit):
        return row
    return row + 1
