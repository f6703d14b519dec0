"""The product configuration: one ROS 2 params YAML feeds the batch simulator and every node.

The ``/**`` section (parameters every node receives) holds the groups ``task.*``,
``trajectory.*``, ``control.*``, ``plant.*`` and, in a workcell config, ``cell.*``
(:mod:`youbot_core.cell_config`; left out, the cell is off); node-specific sections (for example
``lift_node``) hold what only that node uses.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from importlib import resources
from pathlib import Path
from typing import Any

from youbot_core.cell_config import CellConfig
from youbot_core.control import ControlConfig
from youbot_core.declared_params import ALL_NODES, from_mapping, read_params_file, split_groups, to_mapping
from youbot_core.errors import ConfigError
from youbot_core.gain_check import LoopModel, gain_warning
from youbot_core.robot_plant import PlantConfig
from youbot_core.task import Task
from youbot_core.trajectory import (
    TrajectoryOptions,
    TrajectoryPlan,
    plan_trajectory,
    reach_warning,
    segment_duration,
    servo_period,
)

GROUPS = {
    "task": Task,
    "trajectory": TrajectoryOptions,
    "control": ControlConfig,
    "plant": PlantConfig,
    "cell": CellConfig,
}
#: The shipped robot-only configs; ``cell`` (:data:`CELL_CONFIG`) is the shipped workcell.
SHIPPED_CONFIGS = ("default", "overshoot", "newtask")
CELL_CONFIG = "cell"
#: A reference longer than this, s of sim time, gets a word before the run: a capstone task runs 15 to
#: 30 s, and a cube pose typed in centimetres instead of metres runs for half an hour of sim time.
LONG_TASK_S = 120.0
#: Capstone files larger than this together, bytes, get a word too (a long task at a high k).
LARGE_FILES_BYTES = 100e6


@dataclass(frozen=True)
class SimConfig:
    """Everything the closed loop needs: task, reference, controller and plant."""

    task: Task = field(default_factory=Task)
    trajectory: TrajectoryOptions = field(default_factory=TrajectoryOptions)
    control: ControlConfig = field(default_factory=ControlConfig)
    plant: PlantConfig = field(default_factory=PlantConfig)
    cell: CellConfig = field(default_factory=CellConfig)

    @classmethod
    def from_flat(cls, flat: Mapping[str, Any]) -> SimConfig:
        """From ``{"control.kp": 2.0, ...}``: unknown names, wrong types and bad ranges raise ConfigError."""
        grouped = split_groups(flat, tuple(GROUPS))
        return cls(**{g: from_mapping(GROUPS[g], grouped[g], prefix=g + ".") for g in GROUPS})

    @classmethod
    def from_file(cls, path: str | Path) -> SimConfig:
        """From the ``/**`` section of a ROS 2 params file."""
        return cls.from_flat(read_params_file(path).get(ALL_NODES, {}))

    def to_flat(self) -> dict[str, Any]:
        """The inverse of :meth:`from_flat`."""
        return {f"{g}.{k}": v for g in GROUPS for k, v in to_mapping(getattr(self, g)).items()}

    def override(self, group: str, **values: Any) -> SimConfig:
        """A copy with some values of one group replaced, validated like a file."""
        merged = {**to_mapping(getattr(self, group)), **values}
        return replace(self, **{group: from_mapping(GROUPS[group], merged, prefix=group + ".")})

    def plan(self) -> TrajectoryPlan:
        """The reference for this task: the one plan the batch run, the trajectory node and the analysis share.

        A workcell's reference is longer and gated (``youbot_cell.cell_plan``); asking a cell config
        for the robot-only plan is an error rather than a plan the run does not follow.
        """
        if self.cell.enabled:
            raise ConfigError(
                "this config is a workcell (cell.enabled: true): its reference is "
                "youbot_cell.cell_plan.cell_plan, not the eight-segment plan"
            )
        return plan_trajectory(*self.task.poses(), k=self.control.k, options=self.trajectory)

    def reach_warning(self) -> str | None:
        """:func:`youbot_core.trajectory.reach_warning` for this task's plan: one line when rows of the
        reference leave the arm's reach, else None (and None for a workcell, whose trajectory node says it)."""
        return None if self.cell.enabled else reach_warning(self.plan())

    def length_warning(self) -> str | None:
        """One line when the task is far-fetched (:data:`LONG_TASK_S`, :data:`LARGE_FILES_BYTES`): its sim time
        and the size of its capstone files (:func:`youbot_core.outputs.estimated_bytes`), before the run; else
        None (and None for a workcell, whose ``cell.max_run_s`` bounds its run)."""
        from youbot_core.outputs import estimated_bytes

        if self.cell.enabled:
            return None
        plan = self.plan()
        ticks = len(plan.rows) - 1
        sizes = estimated_bytes(ticks, plan.k)
        total = sum(sizes.values())
        duration = ticks * plan.dt
        if duration <= LONG_TASK_S and total <= LARGE_FILES_BYTES:
            return None
        parts = ", ".join(f"{name} {size / 1e6:.0f} MB" for name, size in sizes.items())
        return (
            f"warning: a far-fetched task: its reference runs {duration:.0f} s of sim time ({ticks} servo ticks; "
            f"a capstone task runs 15 to 30 s) and its capstone files take about {total / 1e6:.0f} MB ({parts}): "
            "check the cube poses and the robot's start (metres and radians)"
        )

    @property
    def segment_1_s(self) -> float:
        """Duration (s) of segment 1 (the start to the first standoff), without planning the rows."""
        t = self.task
        return segment_duration(t.tse_initial(), t.tsc_initial() @ t.tce_standoff(), self.trajectory)

    def gain_warning(self, kp: float | None = None, ki: float | None = None) -> str | None:
        """The start-up gain check (:func:`youbot_core.gain_check.gain_warning`) for this config's gains
        (or ``kp``, ``ki``) on its task, anti-windup and plant: one line, or None when the loop settles in segment 1."""
        c = self.control
        kp, ki = c.kp if kp is None else kp, c.ki if ki is None else ki
        return gain_warning(kp, ki, self.segment_1_s, LoopModel.of(self))

    @property
    def dt(self) -> float:
        """Servo period (s)."""
        return servo_period(self.control.k)


def shipped_config(name: str = "default") -> Path:
    """Path of a config shipped with the package: 'default', 'overshoot', 'newtask' or 'cell'."""
    path = Path(str(resources.files("youbot_core") / "config" / f"{name}.yaml"))
    return path
