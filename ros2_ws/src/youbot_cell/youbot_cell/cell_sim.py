"""The batch cell: robot, lift and supervisor together as pure functions, tick by tick, without ROS.

``youbot-sim --config cell.yaml`` runs this (a params file with ``cell.enabled: true``). Each
tick k, in the order the graph's nodes act (every consumer reads the supervisor's outputs of tick
k−1, :data:`youbot_cell.cell_step.NOTHING_GIVEN` before the first):

1. **lift** (``lift_node``): the automatic sequence (waiting for robot clear and work done) or an
   operator command, through the cell guard (:func:`lift_hydraulics.cell_link.guard`), then one
   scan of the emulator: the sensors at t_k, the coils, the cylinders to t_k+1;
2. **cell** (``cell_node``): :func:`youbot_cell.cell_step.cell_tick` on the robot's measured
   configuration (wheel odometry, :class:`youbot_core.odometry.WheelOdometry` as the odometry node steps
   it, and the joint encoders) and the lift's scan;
3. **trajectory**: the gated reference row (:class:`youbot_cell.cell_plan.ReferenceGate`);
4. **controller**: :class:`youbot_cell.zone_guard.GuardedController` (the law, then the zone guard);
5. **plant**: :class:`youbot_core.plant_session.PlantSession` through
   :class:`youbot_cell.cell_plant.CellPlant` (holding on robot hold), with the cube resting on, and
   riding, the platform.

Each stepper is the one the node of that step wraps, so the graph's tick and this one are the same
code.

The run ends once the reference has finished, the lift's sequence is over and the robot is out of
the zone, or at ``cell.max_run_s``. Scenarios script operator actions by tick (:class:`Action`).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Callable

import numpy as np
from numpy.typing import NDArray

from lift_hydraulics.cell_link import GUARDED, CellLink, ground_truth_values, in_cell
from lift_hydraulics.emulator import ScanRecord
from lift_hydraulics.interlock import Command
from lift_hydraulics.lift_faults import Fault, parse_fault_list
from lift_hydraulics.lift_params import LiftParams
from lift_hydraulics.lift_scan import LiftScan
from youbot_core import servo
from youbot_cell.config import CellConfig, CellSimConfig
from youbot_core.control import ControlLaw
from youbot_core.controller import Controller
from youbot_core.declared_params import from_mapping, read_params_file
from youbot_core.errors import ConfigError
from youbot_core.model import N_ARM
from youbot_core.odometry import WheelOdometry
from youbot_core.plant_session import PlantSession
from youbot_core.robot_plant import PlantState
from youbot_core.simulate import summarize
from youbot_core.se3 import row_to_se3
from youbot_cell.cell_plan import CellPlan, ReferenceGate, cell_plan, cell_task
from youbot_cell.cell_invariants import CellSignals
from youbot_cell.cell_plant import CellPlant, run_over
from youbot_cell.cell_report import cell_report, cell_signals, segment_starts_s, timeline
from youbot_cell.cell_step import NOTHING_GIVEN, CellMemory, CellStatus, LiftIO, cell_tick
from youbot_cell.timeline import Timeline
from youbot_cell.zone_guard import GuardedController

#: The node section of the lift's parameters in a params file.
LIFT_SECTION = "lift_node"


@dataclass(frozen=True)
class CellSetup:
    """Everything a cell run needs, from one params file: the robot's config with its ``cell`` group
    (the task's goal on the platform) and the lift's parameters (its working height the cell's)."""

    sim: CellSimConfig
    lift: LiftParams

    @property
    def cell(self) -> CellConfig:
        return self.sim.cell

    @classmethod
    def from_file(cls, path: str | Path, sim: CellSimConfig | None = None) -> "CellSetup":
        """From a params file (``sim``: its ``/**`` part already read, with command-line overrides)."""
        sim = CellSimConfig.from_file(path) if sim is None else sim
        if not sim.cell.enabled:
            raise ConfigError(f"{path}: cell.enabled is not true: not a workcell config")
        return cls.of(sim, from_mapping(LiftParams, read_params_file(path).get(LIFT_SECTION, {})))

    def least_run_s(self) -> tuple[float, float]:
        """(at least how long the run takes, when the lift is ready at the earliest), s, from the plan and the
        lift's own figures: the lift clamps at ``seq_start_s`` and raises to the working height at its
        cylinder's speed before the robot may pass the gate; it lowers and releases only once the robot has
        left the zone, which is not before the reference's "leave" segment starts. A lower bound: the
        run also waits on the supervisor, and the robot leaves the zone during "leave", not at its start."""
        lift, h = self.lift, self.cell.working_height_m
        plan = cell_plan(self.sim.task, self.cell, self.sim.control.k, self.sim.trajectory)
        rows = plan.plan
        ready = (lift.seq_start_s + lift.clamps.extend_s + lift.clamp_build_s + lift.b2_on_delay_s
                 + h / lift.main.extend_speed_m_s)
        first_gate = plan.pick_gate if plan.pick_gate is not None else plan.gate
        wait = max(0.0, ready - first_gate * rows.dt)
        leave = rows.segment_starts_s[rows.segment_names.index("leave")] + wait
        done = leave + h / lift.main.retract_speed_m_s + lift.lower_lag_s + lift.release_s
        return max(rows.duration_s + wait, done), ready

    def fit_warning(self) -> str | None:
        """One line when the run cannot finish within ``cell.max_run_s`` (:meth:`least_run_s`), else None."""
        least, ready = self.least_run_s()
        if least <= self.cell.max_run_s:
            return None
        return (f"warning: the workcell cannot finish within cell.max_run_s = {self.cell.max_run_s:g} s: the robot's "
                f"reference with the wait for the lift (ready at {ready:.2f} s at the earliest), and the lift's lowering "
                f"and release after the robot has left the zone, take at least {least:.2f} s; the run will be cut off "
                "and fail: raise cell.max_run_s")

    @classmethod
    def of(cls, sim: CellSimConfig, lift: LiftParams) -> "CellSetup":
        """Put the parts together: the task's goal onto the platform, the lift's working height the cell's."""
        return cls(replace(sim, task=cell_task(sim.task, sim.cell)), in_cell(lift, sim.cell.working_height_m))


@dataclass(frozen=True)
class Action:
    """An operator action at a tick: ``cell_estop`` (press), ``cell_estop_release``, ``cell_reset``
    (resets the cell and the lift), ``lift_lower`` / ``lift_raise`` / ``lift_release`` (an operator
    request at the lift), ``lift_fault`` / ``lift_fault_clear`` (a fault named ``fault``)."""

    tick: int
    kind: str
    fault: str = ""

    KINDS = ("cell_estop", "cell_estop_release", "cell_reset", "lift_lower", "lift_raise", "lift_release",
             "lift_fault", "lift_fault_clear")

    def __post_init__(self) -> None:
        if self.kind not in self.KINDS:
            raise ConfigError(f"unknown cell action {self.kind!r}: one of {', '.join(self.KINDS)}")
        if self.kind.startswith("lift_fault"):
            Fault(self.fault)


_OPERATOR_COMMAND = {"lift_lower": Command.LOWER, "lift_raise": Command.RAISE, "lift_release": Command.RELEASE}


@dataclass
class CellTrace:
    """Per tick (N): the robot's true configuration (N, 12), the reference row, the supervisor's
    status, the lift's scan records, the cube's pose (N, 4, 4) and the controller's guard reasons."""

    configs: list[NDArray[np.float64]] = field(default_factory=list)
    rows: list[int] = field(default_factory=list)
    status: list[CellStatus] = field(default_factory=list)
    lift: list[ScanRecord] = field(default_factory=list)
    phases: list[str] = field(default_factory=list)
    cube: list[NDArray[np.float64]] = field(default_factory=list)
    guarded: list[str] = field(default_factory=list)
    xerr: list[NDArray[np.float64]] = field(default_factory=list)
    gripper: list[float] = field(default_factory=list)
    limited: list[NDArray[np.bool_]] = field(default_factory=list)  #: (N−1, 5) the limited joints
    saturated: list[bool] = field(default_factory=list)  #: (N−1) a speed was clipped
    final: PlantState | None = None
    support: Callable[[float, float], float] | None = None  #: the surface under a floor point at the end


@dataclass(frozen=True)
class CellRun:
    """A finished cell run: its setup and plan, the trace, and the plant's result."""

    setup: CellSetup
    plan: CellPlan
    trace: CellTrace
    result: dict
    ended: str  #: "done" or "max_run_s"

    @property
    def dt(self) -> float:
        return self.plan.plan.dt

    def truth(self) -> NDArray[np.float64]:
        """(N, 8): the lift's ground truth per tick, as ``lift/ground_truth`` carries it."""
        return np.array([ground_truth_values(r) for r in self.trace.lift])

    def signals(self) -> CellSignals:
        """The run's physical truth, for :func:`youbot_cell.cell_invariants.cell_violations`."""
        return cell_signals(np.asarray(self.trace.configs), self.truth(), self.trace.status, self.setup.cell)

    def segment_starts_s(self) -> list[float]:
        """When each segment of the cell's reference began in this run (s; the gate's wait included)."""
        return segment_starts_s(self.plan, np.asarray(self.trace.rows), self.dt)

    def scene6_rows(self) -> NDArray[np.float64]:
        """(N, 13): φ, x, y, J1..J5, W1..W4, gripper per tick — CoppeliaSim scene 6's format."""
        return np.column_stack([np.asarray(self.trace.configs), np.asarray(self.trace.gripper)])

    def reference_rows(self) -> NDArray[np.float64]:
        """(N, 13): the reference row each tick followed (the gate's wait repeats its row)."""
        return self.plan.plan.rows[np.asarray(self.trace.rows)]

    def timeline(self) -> Timeline:
        """The per-tick arrays of the cell's timeline figure."""
        return timeline(self.plan, self.trace.status, self.truth(), self.signals(), self.dt)

    def summary(self) -> dict:
        """summary.json of a cell run: a robot run's keys (the outcome on the platform), the ``cell``
        section and ``cell_violations`` (youbot_cell.cell_report, as youbot-analyze writes them)."""
        tr = self.trace
        plan = replace(self.plan.plan, segment_starts_s=tuple(self.segment_starts_s()))
        goal = self.setup.sim.task.cube_goal
        out = summarize(self.setup.sim, plan, np.asarray(tr.xerr).reshape(-1, 6), np.asarray(tr.limited, dtype=bool),
                        np.asarray(tr.saturated, dtype=bool), tr.final, self.result.get("safe_stop"),
                        goal_surface_m=tr.support(float(goal[0]), float(goal[1])))
        report, _ = cell_report(self.plan, np.asarray(tr.configs), tr.status, self.truth(), self.setup.cell, self.dt,
                                self.ended)
        return {**out, **report}


def simulate_cell(setup: CellSetup, actions: tuple[Action, ...] = (), *, faults: frozenset[Fault] = frozenset()
                  ) -> CellRun:
    """Run the cell task; ``actions`` script the operator. The lift's faults from the start are its params'
    ``inject_faults`` (as the lift node takes them) and ``faults``."""
    sim, cell, lift_params = setup.sim, setup.sim.cell, setup.lift
    plan = cell_plan(sim.task, cell, sim.control.k, sim.trajectory)
    rows, dt = plan.plan.rows, plan.plan.dt
    session = PlantSession(sim.task, sim.plant, dt, gripper=float(rows[0, 12]))
    plant = CellPlant(session, cell)
    gate = ReferenceGate(plan)
    controller = GuardedController(Controller(ControlLaw.from_config(sim.control, sim.plant)), cell,
                                   servo.PlantStep(dt, sim.plant.max_speed))
    lift_scan = LiftScan.at_rest(lift_params)
    by_tick: dict[int, list[Action]] = {}
    for a in actions:
        by_tick.setdefault(a.tick, []).append(a)
    lift_faults, estop = set(faults) | parse_fault_list(lift_params.inject_faults), False  # estop: the cell's button
    mem, given = CellMemory(), NOTHING_GIVEN
    odometry = WheelOdometry(sim.task.initial_config[:3])
    trace = CellTrace()
    max_ticks = round(cell.max_run_s / dt)
    ended = "max_run_s"
    for tick in range(max_ticks + 1):
        t = tick * dt
        reset, operator = False, Command.NONE
        for a in by_tick.get(tick, ()):
            if a.kind in ("cell_estop", "cell_estop_release"):
                estop = a.kind == "cell_estop"
            elif a.kind == "cell_reset":
                reset = True
            elif a.kind == "lift_fault":
                lift_faults.add(Fault(a.fault))
            elif a.kind == "lift_fault_clear":
                lift_faults.discard(Fault(a.fault))
            else:
                operator = _OPERATOR_COMMAND[a.kind]
        # 1. the lift (lift_node): an operator request passes the cell guard first; refused, the sequence goes on
        link = CellLink(robot_clear=given.outputs.robot_clear, work_done=given.work_done, estop=given.estop,
                        reset=given.reset)
        record = lift_scan.step(t, dt, operator, estop=False, faults=frozenset(lift_faults), link=link)
        lift = LiftIO.from_values(lift_scan.cell_io(asked=operator in GUARDED))
        # 2. the cell (cell_node), on the robot's measured configuration (odometry and joint encoders)
        encoders = session.encoders
        measured = np.concatenate([odometry.update(encoders[3 + N_ARM:]), encoders[3:]])
        mem, status = cell_tick(mem, cell, measured, lift.sample, dt, gripper=session.state.gripper,
                                wants_motion=lift.wants_motion, estop=estop,
                                reset=reset)
        trace.configs.append(session.state.config.copy())
        trace.rows.append(gate.row)
        trace.status.append(status)
        trace.lift.append(record)
        trace.phases.append(lift_scan.seq.phase.value)
        trace.cube.append(session.state.cube.pose.copy())
        trace.gripper.append(session.state.gripper)
        if run_over(gate.row, plan.last, lift, given):
            ended = "done"
            break
        if tick == max_ticks:
            break
        # 3. the reference (trajectory_node), 4. the controller, 5. the plant: on the previous tick's outputs
        row, following = gate.step(given.outputs)
        step = controller.step(measured, row_to_se3(rows[row]), row_to_se3(rows[following]),
                               permit=given.outputs.permit, hold=given.outputs.robot_hold)
        trace.guarded.append(step.reason)
        trace.xerr.append(step.feedback.xerr)
        limited = np.zeros(N_ARM, dtype=bool)
        limited[list(step.feedback.limited_joints)] = True
        trace.limited.append(limited)
        # the platform after this tick's scan; the plant holds on the cell's robot hold, whatever it is commanded
        moved = session.advance(*plant.hold(given, lift, step.controls, float(rows[following, 12])))
        trace.saturated.append(moved.saturated)
        given = status
    result = plant.result(ended)
    trace.final, trace.support = session.state, session.support
    return CellRun(setup, plan, trace, result, ended)

