"""Plant + interlock + faults in one pure scan: read the sensors, run the PLC, drive the cylinders for dt.

Used by the scenario runner, the verification tests and the ROS node alike.
"""

from __future__ import annotations

from collections.abc import Set
from dataclasses import dataclass, field
from typing import Any

from lift_hydraulics import hydraulics, interlock
from lift_hydraulics.coils import Coils
from lift_hydraulics.interlock import Command, InterlockConfig, InterlockState, seconds_to_ns
from lift_hydraulics.lift_faults import Fault, fault_names
from lift_hydraulics.lift_params import LiftParams


@dataclass(frozen=True)
class EmulatorState:
    t: float = 0.0  # scan time, s (the node stamps its messages from the integer clock, not from this)
    plant: hydraulics.PlantState = field(default_factory=hydraulics.PlantState)
    logic: InterlockState = field(default_factory=InterlockState)


#: The fields of a ``lift-scenario`` JSON line, in order.
JSON_FIELDS = (
    "t",
    "state",
    "y1",
    "yn1",
    "y2",
    "yn2",
    "pump",
    "b2",
    "a1",
    "x1_m",
    "p2_pa",
    "b1",
    "clamped",
    "clamp_travel",
    "position_m",
    "clamp_pressure_pa",
    "lift_pressure_pa",
    "line_pressure_pa",
    "estop",
    "faults",
    "fault",
    "monitor",
    "refused",
    "warning",
)


@dataclass(frozen=True)
class ScanRecord:
    """One scan, as seen at scan time ``t``: sensors read, PLC state and coils decided, plant at ``t``."""

    t: float
    state: str
    y1: bool
    yn1: bool
    y2: bool
    yn2: bool
    pump: bool
    b2: bool
    a1: bool
    x1_m: float
    p2_pa: float
    b1: bool  # the pump delivery switch: the pump delivered during the last scan
    clamped: bool  # the physical truth: the clamps hold the workpiece
    clamp_travel: float  # 0 open .. 1 in contact
    position_m: float
    velocity_m_s: float
    clamp_pressure_pa: float
    lift_pressure_pa: float
    line_pressure_pa: float
    estop: bool
    faults: list[str]
    refused: str | None
    fault: str | None  # the interlock's latched fault reason
    monitor: str | None  # ... and the monitor that latched it
    confirmed: bool  # the logic's clamp confirmation (both channels)
    home: bool  # the logic's home (both channels)
    warning: str | None = None  # the logic's warning (a falling hold margin)
    feed_proven: bool = False  # the logic's clamp confirmation with the clamp feed proven: a raise may start

    def to_json_dict(self) -> dict[str, Any]:
        """The fields of a ``lift-scenario`` JSON line."""
        out = {k: getattr(self, k) for k in JSON_FIELDS}
        out["t"] = round(self.t, 9)
        return out


def scan(
    state: EmulatorState,
    command: Command,
    estop: bool,
    faults: Set[Fault],
    params: LiftParams,
    config: InterlockConfig,
    dt: float,
) -> tuple[EmulatorState, ScanRecord]:
    """One PLC scan at ``state.t`` followed by ``dt`` s of plant motion under the decided coils."""
    read = hydraulics.sensors(state.plant, faults, params)
    inputs = interlock.Inputs(
        command=command,
        estop=estop,
        b2=read.b2,
        a1=read.a1,
        x1_m=read.x1_m,
        p2_pa=read.p2_pa,
        powered=Fault.POWER_LOSS not in faults,
        b1=read.b1,
    )
    logic, out = interlock.step(state.logic, inputs, seconds_to_ns(dt), config)
    plant = state.plant
    record = ScanRecord(
        t=state.t,
        state=logic.mode.value,
        y1=out.y1,
        yn1=out.yn1,
        y2=out.y2,
        yn2=out.yn2,
        pump=out.pump,
        b2=read.b2,
        a1=read.a1,
        x1_m=read.x1_m,
        p2_pa=read.p2_pa,
        b1=read.b1,
        clamped=hydraulics.clamps_hold(plant, params),
        clamp_travel=plant.clamp_travel,
        position_m=plant.position_m,
        velocity_m_s=plant.velocity_m_s,
        clamp_pressure_pa=plant.clamp_pressure_pa,
        lift_pressure_pa=plant.lift_pressure_pa,
        line_pressure_pa=plant.line_pressure_pa,
        estop=inputs.estop or command is Command.ESTOP,
        faults=fault_names(faults),
        refused=out.refused,
        fault=logic.fault,
        monitor=logic.fault_monitor.value if logic.fault_monitor else None,
        confirmed=out.confirmed,
        home=out.home,
        warning=out.warning,
        feed_proven=out.feed_proven,
    )
    new_plant = hydraulics.step(plant, out.coils, faults, params, dt)
    return EmulatorState(t=state.t + dt, plant=new_plant, logic=logic), record


def coils_of(record: ScanRecord) -> Coils:
    """The coils a record shows the PLC driving."""
    return Coils(y1=record.y1, yn1=record.yn1, y2=record.y2, yn2=record.yn2, pump=record.pump)
