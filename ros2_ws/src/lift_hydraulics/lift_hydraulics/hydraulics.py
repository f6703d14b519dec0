"""Physics of the lift's hydraulics for one fixed scan ``dt``: main cylinder, clamp circuit, switches, transducers.

Pump (contactor ``pump``, fed through the control-power circuit): it delivers flow only while
its contactor is on, control power is on and the supply is healthy. Without flow nothing moves.

Main cylinder (as built 100/50 x 500 mm, pump flow Q), valve Y1 raise / YN1 lower:

* the **main-line pressure** is a first-order lag (``line_tau_s``): with a motion valve open it
  rises towards the relief setting, and the cylinder moves only once it has reached the pressure
  the motion needs; with the valve centred it decays (the pump unloads);
* raising: the motion needs p1 = (F/eta + p2 A2) / A1 for the load; at or above the relief
  setting (overload) or at the end of the stroke the flow goes over the relief and the
  cylinder stalls, the line at the relief pressure; moving, v = Q / A1;
* lowering goes through a **counterbalance valve** on the piston port (chosen over a meter-out
  flow control valve: the counterbalance valve is also the load-holding valve, leak-tight with no
  pilot, and it meters the overrunning load so the load can never run ahead of the pump; a flow
  control valve sets a speed but holds nothing). It opens only under the pilot pressure
  p2 = (p_set - m g / A1) / (A2 / A1 + R) on the annulus, so lowering needs the pump, and the
  speed is v = Q / A2 whatever the load;
* valves centred, no flow or no power: the counterbalance valve holds the load; it creeps down
  only at ``check_valve_drift_m_s``.

Clamp circuit: a 4/3 valve with spring centre, coil Y2 (clamp) and coil YN2 (release), and
**pilot-operated check valves** on the clamp chambers. Y2 with flow feeds the clamp side: the
clamps travel to contact at Q / (n A) (a piston stroking freely has no pressure), then the
pressure builds as a first-order lag with ``clamp_tau_s``. YN2 with flow pressurises the release
line, which pilots the checks open: the chamber vents with the same lag, and once the release side
out-pushes the clamp side (p below p_supply A_annulus / A_piston) the clamps retract. With the
valve centred (a dead Y2 coil included), no flow, an E-stop or no power, the checks are shut and
the clamps hold what they hold (a leaking seal aside).

Sensors: B2 is a pressure switch with set point and lower reset point (hysteresis); A1 is made at
or below ``a1_made_below_m``; the stroke transducer X1 reads the position and the clamp pressure
transducer P2 the clamp pressure (both the diverse second channels of the interlock); the pump
delivery switch B1 (a flow switch at the pump outlet) reads whether the pump delivered during the
last scan, so the interlock knows the supply is there (a lost supply cancels the motion under way).
Injected faults (:mod:`lift_hydraulics.lift_faults`) act here.
"""

from __future__ import annotations

import math
from collections.abc import Set
from dataclasses import dataclass

from lift_hydraulics import design
from lift_hydraulics.coils import Coils
from lift_hydraulics.lift_faults import Fault
from lift_hydraulics.lift_params import LiftParams

#: What the plant receives is what the PLC drives (:class:`~lift_hydraulics.coils.Coils`).
Valves = Coils


@dataclass(frozen=True)
class PlantState:
    """Physical state. Positions in m, pressures in Pa (gauge), ``clamp_travel`` in [0, 1] of travel to contact."""

    position_m: float = 0.0
    velocity_m_s: float = 0.0
    line_pressure_pa: float = 0.0  # main line, pump side of the valve
    lift_pressure_pa: float = 0.0  # piston side, under the counterbalance valve
    clamp_travel: float = 0.0
    clamp_pressure_pa: float = 0.0
    b2_contact: bool = False  # the switch's own hysteresis memory
    chatter_phase: bool = False
    x1_reading_m: float = 0.0  # what the stroke transducer reads (frozen by x1_frozen)
    p2_reading_pa: float = 0.0  # what the clamp pressure transducer reads (frozen by p2_frozen)
    delivered: bool = False  # the pump delivered flow during the last scan (what B1 reads)


@dataclass(frozen=True)
class Sensors:
    """What the PLC reads: switch signals and transducer readings, after any sensor fault."""

    b2: bool
    a1: bool
    x1_m: float
    p2_pa: float
    b1: bool  # the pump delivered during the last scan


def acting(valves: Valves, faults: Set[Fault]) -> Valves:
    """The coils as they physically act: nothing without control power, Y2 dead with an open coil."""
    if Fault.POWER_LOSS in faults:
        return Valves()
    if Fault.Y2_COIL_OPEN in faults and valves.y2:
        return Valves(y1=valves.y1, yn1=valves.yn1, y2=False, yn2=valves.yn2, pump=valves.pump)
    return valves


def flow_available(valves: Valves, faults: Set[Fault]) -> bool:
    """Whether the pump delivers flow: its contactor on (which needs control power) and the supply healthy."""
    return acting(valves, faults).pump and Fault.SUPPLY_PRESSURE_LOSS not in faults


def releasing(valves: Valves, faults: Set[Fault]) -> bool:
    """Whether the release line is pressurised, so the pilot checks are open and the clamps retract and vent."""
    act = acting(valves, faults)
    return flow_available(valves, faults) and act.yn2 and not act.y2


def load_mass_kg(params: LiftParams, faults: Set[Fault]) -> float:
    """Mass on the main cylinder, kg."""
    return params.overload_kg if Fault.OVERLOAD in faults else params.load_kg


def clamps_hold(state: PlantState, params: LiftParams) -> bool:
    """Whether the clamps physically hold the workpiece: in contact, and mu p A n at least its weight."""
    return state.clamp_travel >= 1.0 and state.clamp_pressure_pa >= params.clamp_hold_pressure_pa


def _lag(value: float, target: float, tau_s: float, dt: float) -> float:
    """Exact first-order lag step (stable for any dt)."""
    return target + (value - target) * math.exp(-dt / tau_s)


def _main_cylinder(
    state: PlantState, act: Valves, flow: bool, params: LiftParams, faults: Set[Fault], dt: float
) -> tuple[float, float, float]:
    """(position, line pressure, piston pressure) after one scan."""
    mass = load_mass_kg(params, faults)
    weight_n = mass * design.GRAVITY_M_S2
    holding_pa = (
        weight_n / params.main.piston_area_m2 if state.position_m > 0.0 else 0.0
    )  # at home it rests on its stops
    line = state.line_pressure_pa
    if flow and act.y1 != act.yn1:
        rising = _lag(line, params.relief_pressure_pa, params.line_tau_s, dt)
        if act.y1:
            needed = design.load_pressure(
                weight_n, params.back_pressure_pa, params.bore_m, params.rod_m, params.efficiency
            )
            if needed < params.relief_pressure_pa and state.position_m < params.stroke_m and rising >= needed:
                position = min(params.stroke_m, state.position_m + params.main.extend_speed_m_s * dt)
                return position, needed, needed
            return state.position_m, rising, max(holding_pa, rising)  # building up, or stalled over the relief
        needed = params.lower_pressure_pa(mass)
        if state.position_m > 0.0 and rising >= needed:
            position = max(0.0, state.position_m - params.main.retract_speed_m_s * dt)
            return position, needed, (weight_n + needed * params.main.annulus_area_m2) / params.main.piston_area_m2
        return state.position_m, rising, holding_pa
    # Valve centred or no flow: the counterbalance valve holds; only its leakage lets the load creep.
    position = max(0.0, state.position_m - params.check_valve_drift_m_s * dt)
    return position, _lag(line, 0.0, params.line_tau_s, dt), holding_pa


def _clamp_circuit(
    state: PlantState, act: Valves, flow: bool, params: LiftParams, faults: Set[Fault], dt: float
) -> tuple[float, float]:
    """(clamp travel, clamp pressure) after one scan. A piston stroking freely has no pressure; pressure builds
    only in contact, and on release the chamber vents before the piston can retract."""
    leak = Fault.CLAMP_LEAK in faults
    travel, pressure = state.clamp_travel, state.clamp_pressure_pa
    if flow and act.y2 and not act.yn2:
        if travel < 1.0:
            return min(1.0, travel + params.clamps.extend_speed_m_s / params.clamp_travel_m * dt), 0.0
        target = params.clamp_supply_pressure_pa * (params.clamp_leak_pressure_ratio if leak else 1.0)
        # The pump fills at the clamp time constant; a leaking seal lets the pressure sag at its own.
        return travel, _lag(pressure, target, params.clamp_leak_tau_s if pressure > target else params.clamp_tau_s, dt)
    if flow and act.yn2 and not act.y2:
        # The release line pilots the clamp-chamber checks open: the chamber vents, and the piston retracts
        # once the release side out-pushes the clamp side.
        if travel >= 1.0 and pressure > params.clamp_retract_pressure_pa:
            return travel, _lag(pressure, 0.0, params.clamp_tau_s, dt)
        return max(0.0, travel - params.clamps.retract_speed_m_s / params.clamp_travel_m * dt), 0.0
    # Locked by the pilot check valves: pressure is trapped unless a seal leaks.
    if leak:
        pressure = _lag(pressure, 0.0, params.clamp_leak_tau_s, dt)
    return travel, pressure


def step(state: PlantState, valves: Valves, faults: Set[Fault], params: LiftParams, dt: float) -> PlantState:
    """Advance the plant by one scan of ``dt`` s with the given coils and active faults."""
    act = acting(valves, faults)
    flow = flow_available(valves, faults)
    position, line, lift_pressure = _main_cylinder(state, act, flow, params, faults, dt)
    travel, clamp_pressure = _clamp_circuit(state, act, flow, params, faults, dt)
    if clamp_pressure >= params.b2_set_pa:
        contact = True
    elif clamp_pressure <= params.b2_reset_pa:
        contact = False
    else:
        contact = state.b2_contact
    return PlantState(
        position_m=position,
        velocity_m_s=(position - state.position_m) / dt,
        line_pressure_pa=line,
        lift_pressure_pa=lift_pressure,
        clamp_travel=travel,
        clamp_pressure_pa=clamp_pressure,
        b2_contact=contact,
        chatter_phase=not state.chatter_phase,
        x1_reading_m=state.x1_reading_m if Fault.X1_FROZEN in faults else position,
        p2_reading_pa=state.p2_reading_pa if Fault.P2_FROZEN in faults else clamp_pressure,
        delivered=flow,
    )


def sensors(state: PlantState, faults: Set[Fault], params: LiftParams) -> Sensors:
    """The signals the PLC reads, with sensor faults applied."""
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
    return Sensors(b2=b2, a1=a1, x1_m=state.x1_reading_m, p2_pa=state.p2_reading_pa, b1=state.delivered)
