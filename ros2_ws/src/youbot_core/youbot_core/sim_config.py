"""The product configuration: one ROS 2 params YAML feeds the batch simulator and every node.

The ``/**`` section (parameters every node receives) holds the robot's groups ``task.*``,
``trajectory.*``, ``control.*`` and ``plant.*`` (:data:`GROUPS`); node-specific sections (for example
``lift_node``) hold what only that node uses. A layer built on top of the robot adds a group of its own
and reads the file through a subclass of :class:`SimConfig` that declares it (the workcell's ``cell.*``:
``youbot_cell.config.CellSimConfig``). This robot-only reader refuses a layer it does not run when the
file switches it on (``<group>.enabled: true``) and leaves a switched-off layer's group to that layer:

>>> SimConfig.from_flat({"control.kp": 3.0, "cell.enabled": False, "cell.zone_radius_m": 0.5}).control.kp
3.0
>>> SimConfig.from_flat({"cell.enabled": True})  # doctest: +ELLIPSIS
Traceback (most recent call last):
...
youbot_core.errors.ConfigError: parameter 'cell.enabled' = true switches on the cell layer, which a robot-only ...
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from importlib import resources
from pathlib import Path
from typing import Any, ClassVar, Self

from youbot_core.control import ControlConfig
from youbot_core.declared_params import (
    ALL_NODES,
    LAYER_SWITCH,
    from_mapping,
    read_params_file,
    short_repr,
    split_groups,
    to_mapping,
)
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

#: The robot's groups, by name: what every robot node and the robot-only tools read.
GROUPS: dict[str, type] = {
    "task": Task,
    "trajectory": TrajectoryOptions,
    "control": ControlConfig,
    "plant": PlantConfig,
}
#: The shipped robot-only configs (a layer ships its own beside them: the workcell's ``cell``).
SHIPPED_CONFIGS = ("default", "overshoot", "newtask")
#: A reference longer than this, s of sim time, gets a word before the run: a capstone task runs 15 to
#: 30 s, and a cube pose typed in centimetres instead of metres runs for half an hour of sim time.
LONG_TASK_S = 120.0
#: Capstone files larger than this together, bytes, get a word too (a long task at a high k).
LARGE_FILES_BYTES = 100e6


@dataclass(frozen=True)
class SimConfig:
    """Everything the closed loop needs: task, reference, controller and plant.

    A layer's subclass adds its group as a field and to :attr:`GROUPS`, and says when it is on
    (:meth:`layer_on`).
    """

    task: Task = field(default_factory=Task)
    trajectory: TrajectoryOptions = field(default_factory=TrajectoryOptions)
    control: ControlConfig = field(default_factory=ControlConfig)
    plant: PlantConfig = field(default_factory=PlantConfig)

    #: The groups this config reads, by name (each a field of that name).
    GROUPS: ClassVar[Mapping[str, type]] = GROUPS

    @classmethod
    def from_flat(cls, flat: Mapping[str, Any]) -> Self:
        """From ``{"control.kp": 2.0, ...}``: unknown names, wrong types and bad ranges raise ConfigError; a
        layer this class does not declare is refused when switched on, and left to the layer when off."""
        ours = {name: value for name, value in flat.items() if not cls._layer_off(name, flat)}
        grouped = split_groups(ours, tuple(cls.GROUPS))
        return cls(**{g: from_mapping(c, grouped[g], prefix=g + ".") for g, c in cls.GROUPS.items()})

    @classmethod
    def _layer_off(cls, name: str, flat: Mapping[str, Any]) -> bool:
        """Whether ``name`` belongs to a layer this class does not declare and the file switches off; a
        layer switched on is a :class:`ConfigError`."""
        group = name.partition(".")[0]
        if group in cls.GROUPS:
            return False
        switch = flat.get(f"{group}.{LAYER_SWITCH}")
        if switch is True:
            raise ConfigError(
                f"parameter '{group}.{LAYER_SWITCH}' = true switches on the {group} layer, which a robot-only "
                "config does not run: read the file with the layer's tools (youbot-sim, youbot-launch)"
            )
        return switch is False

    @classmethod
    def from_file(cls, path: str | Path) -> Self:
        """From the ``/**`` section of a ROS 2 params file. A node's own section may not set a parameter of these
        groups to another value: the batch simulator, every node and the recorded ``/task/config`` read the groups
        from ``/**``, so a ``controller_node: {control: {kp: ...}}`` would change one node alone, unrecorded."""
        nodes = read_params_file(path)
        shared = nodes.get(ALL_NODES, {})
        for section, values in nodes.items():
            for name, value in values.items():
                group = name.split(".", 1)[0]
                if section == ALL_NODES or group not in cls.GROUPS:
                    continue
                if (
                    name not in shared
                    or shared[name] != value
                    or isinstance(value, bool) != isinstance(shared[name], bool)
                ):
                    raise ConfigError(
                        f"parameter file {str(path)!r}: section {section!r} sets {name} = {short_repr(value)}, but "
                        f"the '{group}' group is read from '/**' by youbot-sim, every node and the recorded "
                        f"/task/config: give it under '/**'"
                    )
        return cls.from_flat(shared)

    def to_flat(self) -> dict[str, Any]:
        """The inverse of :meth:`from_flat`."""
        return {f"{g}.{k}": v for g in self.GROUPS for k, v in to_mapping(getattr(self, g)).items()}

    def override(self, group: str, **values: Any) -> Self:
        """A copy with some values of one group replaced, validated like a file."""
        merged = {**to_mapping(getattr(self, group)), **values}
        return replace(self, **{group: from_mapping(self.GROUPS[group], merged, prefix=group + ".")})

    def layer_on(self) -> str | None:
        """The layer on top of the robot this config switches on (its group's name), or None: the robot's
        task alone. The robot-only config runs no layer."""
        return None

    def plan(self) -> TrajectoryPlan:
        """The reference for this task: the one plan the batch run, the trajectory node and the analysis share."""
        return plan_trajectory(*self.task.poses(), k=self.control.k, options=self.trajectory)

    def reach_warning(self) -> str | None:
        """:func:`youbot_core.trajectory.reach_warning` for this task's plan: one line when rows of the
        reference leave the arm's reach, else None."""
        return reach_warning(self.plan())

    def length_warning(self) -> str | None:
        """One line when the task is far-fetched (:data:`LONG_TASK_S`, :data:`LARGE_FILES_BYTES`): its sim time
        and the size of its capstone files (:func:`youbot_core.outputs.estimated_bytes`), before the run; else
        None."""
        from youbot_core.outputs import estimated_bytes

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
    """Path of a config shipped with the package: 'default', 'overshoot' or 'newtask' (:data:`SHIPPED_CONFIGS`),
    or a layer's that ships here: 'cell', the workcell's (``youbot_cell.config.CellSimConfig`` reads it)."""
    path = Path(str(resources.files("youbot_core") / "config" / f"{name}.yaml"))
    return path
