"""The cell's reference: the pick-and-place through a waiting pose outside the lift zone, gated by the permit.

In a cell the cube goes onto the lift's platform (:meth:`youbot_cell.config.CellConfig.goal_height_m`),
and the reference has ten segments, :data:`CELL_SEGMENTS`. The capstone's "carry" is split at the
*waiting pose*: the place standoff moved horizontally out of the zone, at the same height and
orientation, far enough that the whole robot is out, not only the end effector
(:func:`waiting_pose`). "approach" runs from it into the zone, and after "retreat" the reference
"leave"s back to it, out of the zone.

The **gate** is the first row of "approach". The reference advances one row per tick
(:func:`next_row`), except that it stays on a gate until the permit is given, and stays where
it is while the robot is held: so the wait is a whole number of ticks, decided by the previous
tick's supervisor outputs, and repeats exactly in lockstep.

A pick close to the lift may need the zone: the robot's outline, as :func:`resting_clearances`
bounds it behind {e}, comes into the zone on some row before the approach (the chassis stands in
it to reach the cube, or the pick's way passes it). Then the reference gets a second gate, its
first row (:attr:`CellPlan.pick_gate`): the robot waits at its start until the lift is ready and
the permit given, and works its pick inside the permit too. Without that gate the supervisor
would stop a robot that enters the zone while the lift moves (``robot_hold``), and the run would
end at ``cell.max_run_s``.

>>> next_row(5, gates=(5,), last=9, permit=False, hold=False), next_row(5, gates=(5,), last=9, permit=True, hold=False)
(5, 6)
>>> next_row(7, gates=(5,), last=9, permit=False, hold=True), next_row(9, gates=(5,), last=9, permit=True, hold=False)
(7, 9)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from youbot_cell.config import CellConfig, CellSimConfig
from youbot_core.errors import ConfigError
from youbot_core.sim_config import GROUPS as ROBOT_GROUPS
from youbot_core.se3 import SE3, row_to_se3
from youbot_core.task import Task
from youbot_core.model import ARM_REACH, ARM_X_OFFSET, FOOTPRINT_LENGTH, FOOTPRINT_WIDTH, HAND, T_B0
from youbot_core.trajectory import (TrajectoryOptions, TrajectoryPlan, check_reach, interpolate, key_poses, plan_through,
                                    time_scaling)
from youbot_cell.cell_inputs import lift_zone, robot_outline
from youbot_cell.supervisor import Outputs
from youbot_cell.zone import clearance, distances_to_segments

#: Heights (m) that differ by less than this are the same height (0.05 + 0.16 is 0.21 here, not
#: 0.21000000000000002): a thousandth of a millimetre, far below any tolerance of the task.
HEIGHT_TOLERANCE_M = 1e-9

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
    if not any(math.isclose(task.goal_surface_height_m, h, rel_tol=0.0, abs_tol=HEIGHT_TOLERANCE_M)
               for h in (0.0, surface)):
        raise ConfigError(f"parameter 'task.goal_surface_height_m' = {task.goal_surface_height_m} contradicts the "
                          f"cell: its platform's top is at {surface:g} m (cell.platform_height_at_home_m + "
                          "cell.working_height_m); leave it at 0 in a cell")
    return replace(task, goal_surface_height_m=surface)


def as_run(sim: CellSimConfig) -> CellSimConfig:
    """The configuration as the nodes run it: in a cell (``cell.enabled``) the task's goal is on the platform
    (:func:`cell_task`, which also refuses a task that does not fit the cell); otherwise ``sim`` itself."""
    return replace(sim, task=cell_task(sim.task, sim.cell)) if sim.cell.enabled else sim


def published_config(sim: CellSimConfig) -> dict[str, Any]:
    """The flat parameters the plant publishes on /task/config when it runs ``sim``: in a cell, the cell's plant
    publishes every group of :func:`as_run` (the cell's included); alone, the robot's plant publishes the
    robot's groups only (it knows nothing of the cell).

    >>> sorted({name.split(".")[0] for name in published_config(CellSimConfig())})
    ['control', 'plant', 'task', 'trajectory']
    """
    run = as_run(sim)
    flat = run.to_flat()
    return flat if run.layer_on() else {n: v for n, v in flat.items() if n.split(".", 1)[0] in ROBOT_GROUPS}


#: How far behind {e} the chassis centre {b} may rest, in the floor plane (m): at least the arm's
#: first axis' offset from {b} (the arm base's, T_b0, and the shoulder's), at most that plus the arm
#: at full reach (upper arm, forearm and hand).
BASE_BEHIND_MIN_M = float(T_B0[0, 3]) + ARM_X_OFFSET
REACH_BEHIND_M = BASE_BEHIND_MIN_M + ARM_REACH + HAND
#: Radius of a circle about {b} that holds the chassis footprint (m).
FOOTPRINT_RADIUS_M = math.hypot(FOOTPRINT_LENGTH, FOOTPRINT_WIDTH) / 2.0
#: Directions tried for the waiting pose, from the one towards the cube's start (rad, either side).
_TURNS = np.radians(np.arange(0.0, 181.0, 10.0))
_STEP_M, _FURTHEST_M, _SAMPLES = 0.02, 2.0, 41


def headings(poses: NDArray[np.float64]) -> NDArray[np.float64]:
    """(n, 2) floor-plane directions the chassis faces when {e} is at each of ``poses`` (n, 4, 4) with
    the arm straight ahead (θ1 = 0, where the controller's posture task holds it): z_e projected on
    the floor, or −x_e where z_e is (near) vertical (then x_e is horizontal)."""
    z, x = poses[:, :2, 2], -poses[:, :2, 0]
    zn, xn = np.hypot(z[:, 0], z[:, 1]), np.hypot(x[:, 0], x[:, 1])
    use_z = zn > 0.1
    out = np.where(use_z[:, None], z / np.maximum(zn, 1e-12)[:, None], x / np.maximum(xn, 1e-12)[:, None])
    return out


def heading(pose: SE3) -> NDArray[np.float64]:
    """:func:`headings` of one pose.

    >>> [round(float(v), 3) for v in heading(np.array([[0, 0, 1, 0], [0, 1, 0, 0], [-1, 0, 0, 0], [0, 0, 0, 1.0]]))]
    [1.0, 0.0]
    """
    return headings(pose[None])[0]


def resting_clearances(ee_xy: NDArray[np.float64], facing: NDArray[np.float64], cell: CellConfig) -> NDArray:
    """How far outside the zone (m) a robot is whose {e} is at ``ee_xy[i]`` and whose chassis faces
    ``facing[i]`` (floor plane, (n, 2) each): the arm within the link margin of the line from {e}
    back :data:`REACH_BEHIND_M`, the chassis centre on that line at least :data:`BASE_BEHIND_MIN_M`
    behind {e}, its footprint within :data:`FOOTPRINT_RADIUS_M` of it.

    >>> c = CellConfig(lift_xy=[0.0, 0.0], zone_radius_m=0.45)
    >>> out = resting_clearances(np.array([[1.0, 0.0], [1.0, 0.0]]), np.array([[-1.0, 0.0], [1.0, 0.0]]), c)
    >>> round(float(out[0]), 3), bool(out[1] < 0)  # facing the lift: out; its back to it: inside
    (0.403, True)
    """
    axis = np.asarray(cell.lift_xy, dtype=float)
    far = ee_xy - REACH_BEHIND_M * facing
    arm = distances_to_segments(axis, ee_xy, far) - cell.link_margin_m
    chassis = distances_to_segments(axis, ee_xy - BASE_BEHIND_MIN_M * facing, far) - FOOTPRINT_RADIUS_M
    return np.minimum(arm, chassis) - cell.zone_radius_m


def resting_clearance(ee_xy: NDArray[np.float64], facing: NDArray[np.float64], cell: CellConfig) -> float:
    """:func:`resting_clearances` of one robot."""
    return float(resting_clearances(ee_xy[None], facing[None], cell)[0])


def waiting_pose(task: Task, cell: CellConfig, options: TrajectoryOptions = TrajectoryOptions()) -> SE3:
    """The place standoff moved horizontally out of the lift zone: same height and orientation, {e}
    at least ``wait_clearance_m`` outside the zone's wall and the whole robot behind it outside too
    (:func:`resting_clearance`), and the carry to it from the pick standoff outside all along (a pick
    close to the zone may start "inside" by this cautious outline: then the carry goes no deeper).

    Among the directions from the lift's axis, the one towards the cube's start comes first, then
    ever wider turns either side; each at the nearest distance that works; the shortest way round
    (pick standoff to waiting pose to place standoff) wins. ConfigError when nothing within 2 m does.

    >>> c = CellConfig(lift_xy=[1.5, 0.0], zone_radius_m=0.45, wait_clearance_m=0.3)
    >>> t = cell_task(Task(cube_initial=[0.0, 0.0, 0.0], cube_goal=[1.5, 0.0, 0.0], initial_config=[0.0] * 8), c)
    >>> [round(float(v), 3) for v in waiting_pose(t, c)[:2, 3]]
    [0.75, 0.0]
    """
    place = task.tsc_final() @ task.tce_standoff()
    pick = task.tsc_initial() @ task.tce_standoff()
    axis = np.asarray(cell.lift_xy, dtype=float)
    toward = pick[:2, 3] - axis
    norm = float(np.hypot(*toward))
    base = float(np.arctan2(toward[1], toward[0])) if norm > 1e-9 else math.pi  # a pick on the axis: wait on -x
    facing = heading(place)
    samples = np.linspace(0.0, 1.0, _SAMPLES)
    best: tuple[float, SE3] | None = None
    for turn in _TURNS:
        for angle in sorted({base + turn, base - turn}):
            direction = np.array([math.cos(angle), math.sin(angle)])
            for d in np.arange(cell.zone_radius_m + cell.wait_clearance_m, cell.zone_radius_m + _FURTHEST_M, _STEP_M):
                pose = place.copy()
                pose[:2, 3] = axis + d * direction
                if resting_clearance(pose[:2, 3], facing, cell) < 0.0:
                    continue
                carry = interpolate(pick, pose, time_scaling(samples, options.scaling), options.path)
                along = resting_clearances(carry[:, :2, 3], headings(carry), cell)
                if along.min() < min(0.0, along[0]):  # out of the zone all along (or no deeper than the pick)
                    continue
                way = float(np.hypot(*(pose[:2, 3] - pick[:2, 3])) + np.hypot(*(place[:2, 3] - pose[:2, 3])))
                if best is None or way < best[0] - 1e-9:
                    best = (way, pose)
                break
        if best is not None and turn >= math.radians(90.0):
            break  # a quarter turn either way tried: the rest lies behind the lift, seen from the pick
    if best is None:
        raise ConfigError(f"no waiting pose within {_FURTHEST_M:g} m of the lift zone keeps the robot out of it "
                          f"(cell.lift_xy = {tuple(cell.lift_xy)}, cell.zone_radius_m = {cell.zone_radius_m:g}): "
                          "move the lift or the cube's start")
    return best[1]


@dataclass(frozen=True)
class CellPlan:
    """The cell's reference (:data:`CELL_SEGMENTS`), the row of its gate, and its first row when the pick
    needs the zone too (:attr:`pick_gate`; None when it does not)."""

    plan: TrajectoryPlan
    gate: int
    pick_gate: int | None = None

    @property
    def gates(self) -> tuple[int, ...]:
        """Every row on which the reference waits for the permit."""
        return (self.gate,) if self.pick_gate is None else (self.pick_gate, self.gate)

    def following(self, row: int, given: Outputs) -> int:
        """The row after ``row`` (:func:`next_row`) on the supervisor's outputs the consumers act on."""
        return next_row(row, gates=self.gates, last=self.last, permit=given.permit, hold=given.robot_hold)

    @property
    def last(self) -> int:
        """The last row: the reference stays on it once there."""
        return len(self.plan.rows) - 1


class ReferenceGate:
    """The gated reference one tick at a time, a stepper that owns the row the robot follows.

    The trajectory node publishes its rows, the plant node follows it to know when the reference
    has finished, and the batch cell steps one: each acts on the supervisor's outputs of the
    previous tick, so all three hold the same row at every tick.

    >>> from types import SimpleNamespace
    >>> from youbot_cell.supervisor import Outputs
    >>> gate = ReferenceGate(CellPlan(plan=SimpleNamespace(rows=range(4)), gate=1))  # rows 0..3, the gate on 1
    >>> gate.step(Outputs()), gate.step(Outputs()), gate.step(Outputs(permit=True)), gate.finished
    ((0, 1), (1, 1), (1, 2), False)
    """

    def __init__(self, plan: CellPlan) -> None:
        self.plan = plan
        self.row = 0

    def step(self, given: Outputs) -> tuple[int, int]:
        """(this tick's row, the next tick's) on ``given``, the outputs this tick acts on; moves to the next."""
        now = self.row
        self.row = self.plan.following(now, given)
        return now, self.row

    @property
    def finished(self) -> bool:
        """Whether the reference is on its last row (it stays there)."""
        return self.row >= self.plan.last


def cell_plan(task: Task, cell: CellConfig, k: int, options: TrajectoryOptions) -> CellPlan:
    """Plan the cell's ten segments for ``task`` (already :func:`cell_task`'s) at ``k`` rows per 0.01 s."""
    if not math.isclose(task.goal_surface_height_m, cell.platform_height_m(cell.working_height_m)):
        task = cell_task(task, cell)
    pick = key_poses(*task.poses())
    wait = waiting_pose(task, cell, options)
    check_reach(pick)
    poses = (*pick[:5], wait, *pick[5:], wait)
    plan = plan_through(poses, CELL_SEGMENTS, CELL_GRIPPER, k, options)
    gate = plan.segment_start_tick(GATE_SEGMENT)
    before_approach = np.array([row_to_se3(r) for r in plan.rows[:gate]])
    return CellPlan(plan, gate, 0 if pick_needs_zone(before_approach, cell) else None)


def pick_needs_zone(poses: NDArray[np.float64], cell: CellConfig) -> bool:
    """Whether the robot may be in the lift zone with {e} at any of ``poses`` ((n, 4, 4): the reference
    before the approach): its outline behind {e} (:func:`resting_clearances`) comes within the zone's wall.

    >>> c = CellConfig(lift_xy=[1.5, 0.0], zone_radius_m=0.45)
    >>> picks = [key_poses(*Task(cube_initial=[x, 0.0, 0.0]).poses())[1:3] for x in (0.0, 2.1)]
    >>> [pick_needs_zone(np.array(p), c) for p in picks]  # standoff and grasp: far off, and beyond the lift
    [False, True]
    """
    return bool(np.any(resting_clearances(poses[:, :2, 3], headings(poses), cell) < 0.0))


def next_row(row: int, *, gates: tuple[int, ...], last: int, permit: bool, hold: bool) -> int:
    """The reference row of the next tick: one on, except on a gate without the permit, at the
    end, or while the robot is held."""
    if hold or row >= last or (row in gates and not permit):
        return row
    return row + 1
