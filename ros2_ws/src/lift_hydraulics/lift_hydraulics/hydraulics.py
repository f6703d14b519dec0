"""Physics of the lift's hydraulics for one fixed scan ``dt``: main cylinder, clamp circuit, B2 and A1.

Main cylinder (as built 100/50 x 500 mm, pump flow Q):

* raising (Y1): v = Q / A_piston, piston pressure p1 = (F/eta + p2 A2) / A1 from the load;
  if p1 would exceed the relief setting, the pump flow goes over the relief and the
  cylinder stalls at the relief pressure (overload), as it does at the end of the stroke;
* lowering (YN1): v = Q / A_annulus; the pump pressure on the rod side pilots the check valve open;
* otherwise the **pilot-operated check valve** on the piston port holds the load: it creeps
  down only at ``check_valve_drift_m_s``, with or without power and supply.

Clamp circuit, fail-safe arrangement: Y2 energised feeds the clamp side (clamp); Y2
de-energised feeds the release side. **Pilot-operated check valves on the clamp chambers**
let oil out only when the release line is pressurised, that is when Y2 is off *and* the
pump runs. The pump contactor is supplied through the control-power circuit, so a loss of
control power or of supply locks the clamps where they are (see README "Fail-safe
clamping"). Clamp motion is a constant-speed travel to contact, then pressure builds as a
first-order lag with ``clamp_tau_s``.

Sensors: B2 is a pressure switch with set point and lower reset point (hysteresis); A1 is
made at or below ``a1_made_below_m``. Injected faults (:mod:`lift_hydraulics.lift_faults`) act here.
"""

from __future__ import annotations

import math
from collections.abc import Set
from dataclasses import dataclass, replace

from lift_hydraulics import design
from lift_hydraulics.lift_faults import Fault
from lift_hydraulics.lift_params import LiftParams


@dataclass(frozen=True)
class Valves:
    """Solenoid coils as driven by the PLC (before the plant applies power loss)."""

    y1: bool = False
    yn1: bool = False
    y2: bool = False


@dataclass(frozen=True)
class PlantState:
    """Physical state. Positions in m, pressures in Pa (gauge), ``clamp_travel`` in [0, 1] of travel to contact."""

    position_m: float = 0.0
    velocity_m_s: float = 0.0
    lift_pressure_pa: float = 0.0
    clamp_travel: float = 0.0
    clamp_pressure_pa: float = 0.0
    b2_contact: bool = False  # the switch's own hysteresis memory
    chatter_phase: bool = False


@dataclass(frozen=True)
class Sensors:
    """What the PLC reads: the switch signals, after any sensor fault."""

    b2: bool
    a1: bool


def supply_available(faults: Set[Fault]) -> bool:
    """Whether the pump delivers flow and pressure."""
    return Fault.SUPPLY_PRESSURE_LOSS not in faults and Fault.POWER_LOSS not in faults


def load_mass_kg(params: LiftParams, faults: Set[Fault]) -> float:
    return params.overload_kg if Fault.OVERLOAD in faults else params.load_kg


def clamped(state: PlantState, params: LiftParams) -> bool:
    """Whether the clamps physically hold the workpiece: in contact and above the holding pressure."""
    return state.clamp_travel >= 1.0 and state.clamp_pressure_pa >= params.clamp_hold_pressure_pa


def _lag(value: float, target: float, tau_s: float, dt: float) -> float:
    """Exact first-order lag step (stable for any dt)."""
    return target + (value - target) * math.exp(-dt / tau_s)


def _main_cylinder(state: PlantState, valves: Valves, params: LiftParams, faults: Set[Fault], dt: float
                   ) -> tuple[float, float, float]:
    """(position, velocity, piston pressure) after one scan."""
    weight_n = load_mass_kg(params, faults) * design.GRAVITY_M_S2
    holding_pa = weight_n / params.piston_area_m2 if state.position_m > 0.0 else 0.0
    supply = supply_available(faults)
    if valves.y1 and not valves.yn1 and supply:
        needed_pa = design.load_pressure(weight_n, params.back_pressure_pa, params.bore_m, params.rod_m,
                                         params.efficiency)
        if needed_pa >= params.relief_pressure_pa or state.position_m >= params.stroke_m:
            return state.position_m, 0.0, params.relief_pressure_pa
        position = min(params.stroke_m, state.position_m + params.raise_speed_m_s * dt)
        return position, (position - state.position_m) / dt, needed_pa
    if valves.yn1 and not valves.y1 and supply:
        position = max(0.0, state.position_m - params.lower_speed_m_s * dt)
        return position, (position - state.position_m) / dt, holding_pa
    # The pilot check valve is closed: only its leakage lets the load creep down.
    position = max(0.0, state.position_m - params.check_valve_drift_m_s * dt)
    return position, (position - state.position_m) / dt, holding_pa


def _clamp_circuit(state: PlantState, valves: Valves, params: LiftParams, faults: Set[Fault], dt: float
                   ) -> tuple[float, float]:
    """(clamp travel, clamp pressure) after one scan."""
    supply = supply_available(faults)
    leak = Fault.CLAMP_LEAK in faults
    rate = params.clamp_speed_m_s / params.clamp_travel_m * dt
    travel, pressure = state.clamp_travel, state.clamp_pressure_pa
    if valves.y2 and supply:
        if travel < 1.0:
            return min(1.0, travel + rate), _lag(pressure, 0.0, params.clamp_tau_s, dt)
        target = params.clamp_supply_pressure_pa * (params.clamp_leak_pressure_ratio if leak else 1.0)
        return travel, _lag(pressure, target, params.clamp_tau_s, dt)
    if not valves.y2 and supply:
        # Release line pressurised: it pilots the clamp-chamber check valves open.
        return max(0.0, travel - rate), _lag(pressure, 0.0, params.clamp_tau_s, dt)
    # Locked by the pilot check valves (no supply): pressure is trapped unless a seal leaks.
    if leak:
        pressure = _lag(pressure, 0.0, params.clamp_leak_tau_s, dt)
    return travel, pressure


def step(state: PlantState, valves: Valves, faults: Set[Fault], params: LiftParams, dt: float) -> PlantState:
    """Advance the plant by one scan of ``dt`` s with the given coils and active faults."""
    if Fault.POWER_LOSS in faults:
        valves = Valves()  # no control power: every coil drops
    position, velocity, lift_pressure = _main_cylinder(state, valves, params, faults, dt)
    travel, clamp_pressure = _clamp_circuit(state, valves, params, faults, dt)
    if clamp_pressure >= params.b2_set_pa:
        contact = True
    elif clamp_pressure <= params.b2_reset_pa:
        contact = False
    else:
        contact = state.b2_contact
    return replace(
        state,
        position_m=position,
        velocity_m_s=velocity,
        lift_pressure_pa=lift_pressure,
        clamp_travel=travel,
        clamp_pressure_pa=clamp_pressure,
        b2_contact=contact,
        chatter_phase=not state.chatter_phase,
    )


def sensors(state: PlantState, faults: Set[Fault], params: LiftParams) -> Sensors:
    """The switch signals the PLC reads, with sensor faults applied."""
    b2 = state.b2_contact
    if Fault.B2_CHATTER in faults:
        b2 = state.chatter_phase
    if Fault.B2_STUCK_OPEN in faults:
        b2 = False
    if Fault.B2_STUCK_CLOSED in faults:
        b2 = True
    a1 = state.position_m <= params.a1_made_below_m
    if Fault.A1_STUCK_OPEN in faults:
        a1 = False
    if Fault.A1_STUCK_CLOSED in faults:
        a1 = True
    return Sensors(b2=b2, a1=a1)
