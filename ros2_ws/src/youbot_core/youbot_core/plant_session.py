"""One run of the kinematic plant: the world, its safety latch and its verdict, without ROS.

:class:`PlantSession` is what both runs of the plant share. The plant node feeds it one tick at a
time (:meth:`PlantSession.advance`: the controls and gripper command of a message set) and
publishes what it returns; the closed loop of ``simulate``/``simulate_batch`` moves the robot in
compiled loops and hands the session each stretch between gripper events
(:meth:`PlantSession.moved`). Either way the robot moves through :func:`youbot_core.servo.next_state`'s
NextState, the gripper and the cube through :meth:`PlantSession.gripper_event`, and the result
(``/plant/result``, the plant part of ``summary.json``) through :func:`verdict`, so the node and
the simulators cannot disagree.

Safe stop: after ``safe_stop_bad_commands`` ignored commands, or when the gripper closes on
nothing (a missed grasp: the cube is not where the robot thinks), the session latches a safe
stop with its reason: it holds (zero speeds, the gripper as it is, no fault noise) for the rest
of the run. Faults (:mod:`youbot_core.plant_faults`) are drawn from the session's own seeded
generator, in the node's order: the tick's noise when it advances, then the drop of its state.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray

from youbot_core import servo
from youbot_core.cube import CubeState, cube_step, settle_on_floor
from youbot_core.declared_params import to_mapping
from youbot_core.model import CONTROLS_LEN, N_ARM, N_WHEELS, end_effector_pose, wrap_angle
from youbot_core.plant_faults import PlantFaults, apply_faults, drop_state, fault_generator
from youbot_core.robot_plant import PlantConfig, PlantState, initial_plant_state
from youbot_core.se3 import yaw_of
from youbot_core.task import CUBE_SIZE, Task

#: The safe-stop reason of a missed grasp.
GRASP_MISSED = "grasp missed: the gripper closed on nothing"


def verdict(task: Task, cube: CubeState, goal_surface_m: float | None = None) -> dict:
    """The task's outcome from the cube alone: grasped, placed, where, how far from the goal, success.

    Success: grasped, released, within ``task.place_tolerance_m`` (m, in the floor plane, and
    again in height: on its goal surface) and ``task.place_tolerance_rad`` (yaw) of the goal.
    ``cube_final_height_m`` and ``cube_goal_height_m`` are the cube centre's heights (m).
    ``goal_surface_m``: where the goal's surface is now (m; a lift platform that has moved since the
    place), if not at ``task.goal_surface_height_m``.
    """
    goal = task.tsc_final()
    if goal_surface_m is not None:
        goal[2, 3] = goal_surface_m + CUBE_SIZE / 2
    pose = cube.pose
    pos_err = float(math.hypot(pose[0, 3] - goal[0, 3], pose[1, 3] - goal[1, 3]))
    height_err = float(abs(pose[2, 3] - goal[2, 3]))
    yaw_err = float(abs(wrap_angle(yaw_of(pose) - yaw_of(goal))))
    grasped = bool(cube.grasped_ever)
    placed = bool(cube.released and not cube.attached)
    return {
        "grasped": grasped,
        "placed": placed,
        "cube_final": [float(pose[0, 3]), float(pose[1, 3]), float(yaw_of(pose))],
        "cube_goal": [float(goal[0, 3]), float(goal[1, 3]), float(yaw_of(goal))],
        "cube_final_height_m": float(pose[2, 3]),
        "cube_goal_height_m": float(goal[2, 3]),
        "cube_goal_position_error_m": pos_err,
        "cube_goal_yaw_error_rad": yaw_err,
        "success": bool(
            grasped
            and placed
            and pos_err <= task.place_tolerance_m
            and height_err <= task.place_tolerance_m
            and yaw_err <= task.place_tolerance_rad
        ),
    }


@dataclass(frozen=True)
class Tick:
    """What one :meth:`PlantSession.advance` did: a speed was clipped; a safe stop latched now (its reason)."""

    saturated: bool
    safe_stop: str | None = None


class PlantSession:
    """The world of one run, from the task's start: NextState, the gripper and the cube, the safe-stop latch.

    ``dt``: servo period (s). ``gripper``: the gripper at tick 0 (0 open, 1 closed).
    """

    def __init__(
        self,
        task: Task,
        plant: PlantConfig,
        dt: float,
        *,
        gripper: float = 0.0,
        faults: PlantFaults = PlantFaults(),
        safe_stop_bad_commands: int = 10,
    ) -> None:
        self.task, self.plant, self.dt, self.faults = task, plant, float(dt), faults
        self.safe_stop_bad_commands = safe_stop_bad_commands
        self.state: PlantState = initial_plant_state(task.initial_robot_config(), gripper, task.tsc_initial())
        self.tce_grasp = task.tce_grasp()
        self.max_speed = plant.max_speed
        self.step_settings = servo.PlantStep(self.dt, self.max_speed)
        self.rng = fault_generator(faults)
        #: Steps taken so far (tick k of the run is reached after k steps).
        self.steps = 0
        self.saturations = 0
        self.bad_commands = 0
        #: Why the session latched a safe stop, or None.
        self.safe_stop: str | None = None
        #: Wheel turning lost to slip (rad): the encoders saw it, the chassis did not.
        self.encoder_offset = np.zeros(N_WHEELS)
        #: The joint speeds the robot turns at (rad/s, NextState order), clipped, as the encoders see them.
        self.joint_speeds = np.zeros(CONTROLS_LEN)
        #: The height (m) of the surface under a floor point (x, y): None is the floor everywhere; a
        #: cell puts its lift platform here (youbot_cell), and a released cube rests on it.
        self.support: Callable[[float, float], float] | None = None

    # --- the robot's motion -------------------------------------------------------------------
    def advance(self, controls: NDArray[np.float64], gripper: float) -> Tick:
        """One tick of ``controls`` (NextState order, rad/s) and a gripper command: faults, NextState, cube."""
        applied = turning = controls
        if self.faults.active:
            faulty = apply_faults(controls, self.faults, self.rng, self.max_speed)
            applied = faulty.applied
            turning = applied.copy()
            turning[N_ARM:] += faulty.encoder_extra
            self.encoder_offset = self.encoder_offset + faulty.encoder_extra * self.dt
        if self.safe_stop is not None:
            applied = turning = np.zeros(CONTROLS_LEN)
        config, saturated = servo.next_state(self.state.config, applied, self.step_settings)
        self.joint_speeds = np.clip(turning, -self.max_speed, self.max_speed)
        latched = self.moved(config, 1, int(saturated), saturated, gripper)
        self.support_moved()
        return Tick(saturated, latched)

    def moved(
        self, config: NDArray[np.float64], steps: int, saturations: int, last_saturated: bool, gripper: float
    ) -> str | None:
        """The robot is at ``config`` after ``steps`` more steps with the gripper steady (``saturations`` of
        them clipped a speed, the last one if ``last_saturated``), and ``gripper`` is the last step's
        command. Returns the safe stop this latched, if any."""
        self.state = PlantState(config, self.state.gripper, self.state.cube, bool(last_saturated))
        self.steps += steps
        self.saturations += saturations
        return self.gripper_event(gripper)

    def gripper_event(self, gripper: float) -> str | None:
        """Apply the gripper command at the current pose: the cube is caught, carried or released.

        Closing on no cube latches the missed-grasp safe stop (returned); in a safe stop the
        gripper holds whatever it is commanded.
        """
        was = self.state.gripper
        now = was if self.safe_stop is not None else float(gripper)
        closing = was < 0.5 <= now
        cube = cube_step(
            self.state.cube,
            end_effector_pose(self.state.config),
            was,
            now,
            self.tce_grasp,
            self.plant.grasp_tolerance,
            self.support,
        )
        self.state = PlantState(self.state.config, now, cube, self.state.speed_saturated)
        if closing and not cube.attached:
            return self.latch_safe_stop(GRASP_MISSED)
        return None

    def support_moved(self) -> None:
        """The surface under a resting cube has moved (a lift platform): the cube rides on it. Each
        :meth:`advance` ends with this, so set :attr:`support` to the surface after the tick first."""
        cube = self.state.cube
        if cube.released and not cube.attached and self.support is not None:
            pose = cube.pose
            settled = settle_on_floor(pose, self.support(float(pose[0, 3]), float(pose[1, 3])))
            self.state = PlantState(
                self.state.config, self.state.gripper, replace(cube, pose=settled), self.state.speed_saturated
            )

    # --- safety --------------------------------------------------------------------------------
    def latch_safe_stop(self, why: str) -> str | None:
        """Hold for the rest of the run; returns ``why`` if this latched it, None if a stop was latched before."""
        if self.safe_stop is not None:
            return None
        self.safe_stop = why
        return why

    def bad_command(self) -> str | None:
        """Count an ignored command; returns the safe stop it latches, if it is the ``safe_stop_bad_commands``-th."""
        self.bad_commands += 1
        if self.bad_commands >= self.safe_stop_bad_commands:
            return self.latch_safe_stop(f"{self.bad_commands} commands ignored")
        return None

    def state_dropped(self) -> bool:
        """Whether this tick's joint state is lost (fault injection; one draw per call when a drop rate is set)."""
        return drop_state(self.faults, self.rng)

    @property
    def holding(self) -> bool:
        """Whether a safe stop holds the robot."""
        return self.safe_stop is not None

    @property
    def encoders(self) -> NDArray[np.float64]:
        """The configuration as the joint encoders report it (wheels include the turning lost to slip)."""
        out = self.state.config.copy()
        out[3 + N_ARM :] += self.encoder_offset
        return out

    # --- the outcome ----------------------------------------------------------------------------
    def result(self, rejected_inputs: dict | None = None) -> dict:
        """``/plant/result``: ticks, simulated time, :func:`verdict`, saturations, rejected inputs,
        injected faults (if any) and the safe stop (if one latched)."""
        goal = self.task.cube_goal
        surface = None if self.support is None else self.support(float(goal[0]), float(goal[1]))
        out = {
            "ticks": self.steps + 1,
            "sim_time_s": round(self.steps * self.dt, 9),
            **verdict(self.task, self.state.cube, surface),
            "speed_saturations": self.saturations,
            "rejected_inputs": dict(rejected_inputs or {}),
        }
        if self.faults.active:
            out["injected_faults"] = to_mapping(self.faults)
        if self.safe_stop is not None:
            out["safe_stop"] = self.safe_stop
        return out
