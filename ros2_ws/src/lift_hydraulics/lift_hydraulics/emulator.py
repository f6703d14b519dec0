"""Plant + interlock + faults in one pure scan: read the switches, run the PLC, drive the cylinders for dt.

Used by the scenario runner, the verification tests and the ROS node alike.
"""

from __future__ import annotations

from collections.abc import Set
from dataclasses import dataclass, field
from typing import Any

from lift_hydraulics import hydraulics, interlock
from lift_hydraulics.lift_faults import Fault, fault_names
from lift_hydraulics.interlock import Command, InterlockConfig, InterlockState
from lift_hydraulics.lift_params import LiftParams


@dataclass(frozen=True)
class EmulatorState:
    t: float = 0.0
    plant: hydraulics.PlantState = field(default_factory=hydraulics.PlantState)
    logic: InterlockState = field(default_factory=InterlockState)


@dataclass(frozen=True)
class ScanRecord:
    """One scan, as seen at scan time ``t``: switches read, PLC state and coils decided, plant at ``t``."""

    t: float
    state: str
    y1: bool
    yn1: bool
    y2: bool
    b2: bool
    a1: bool
    clamped: bool
    position_m: float
    velocity_m_s: float
    clamp_pressure_pa: float
    lift_pressure_pa: float
    estop: bool
    faults: list[str]
    refused: str | None
    fault: str | None  # the interlock's latched fault reason
    b2_debounced: bool
    home: bool

    def to_json_dict(self) -> dict[str, Any]:
        """The fields of a ``lift-scenario`` JSON line."""
        keys = ("t", "state", "y1", "yn1", "y2", "b2", "a1", "clamped", "position_m", "clamp_pressure_pa",
                "lift_pressure_pa", "estop", "faults", "refused")
        out = {k: getattr(self, k) for k in keys}
        out["t"] = round(self.t, 9)
        return out


def scan(state: EmulatorState, command: Command, estop: bool, faults: Set[Fault], params: LiftParams,
         config: InterlockConfig, dt: float) -> tuple[EmulatorState, ScanRecord]:
    """One PLC scan at ``state.t`` followed by ``dt`` s of plant motion under the decided coils."""
    switches = hydraulics.sensors(state.plant, faults, params)
    inputs = interlock.Inputs(command=command, estop=estop, b2=switches.b2, a1=switches.a1,
                              powered=Fault.POWER_LOSS not in faults)
    logic, out = interlock.step(state.logic, inputs, dt, config)
    record = ScanRecord(
        t=state.t,
        state=logic.mode.value,
        y1=out.y1,
        yn1=out.yn1,
        y2=out.y2,
        b2=switches.b2,
        a1=switches.a1,
        clamped=hydraulics.clamped(state.plant, params),
        position_m=state.plant.position_m,
        velocity_m_s=state.plant.velocity_m_s,
        clamp_pressure_pa=state.plant.clamp_pressure_pa,
        lift_pressure_pa=state.plant.lift_pressure_pa,
        estop=inputs.estop or command is Command.ESTOP,
        faults=fault_names(faults),
        refused=out.refused,
        fault=logic.fault,
        b2_debounced=out.b2_debounced,
        home=out.home,
    )
    valves = hydraulics.Valves(y1=out.y1, yn1=out.yn1, y2=out.y2)
    new_plant = hydraulics.step(state.plant, valves, faults, params, dt)
    return EmulatorState(t=state.t + dt, plant=new_plant, logic=logic), record
