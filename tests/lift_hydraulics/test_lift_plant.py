"""The cylinder physics of the plant, each expectation derived from the closed form in the comment."""

from __future__ import annotations

import math
from dataclasses import replace

import pytest

from lift_hydraulics import design, hydraulics
from lift_hydraulics.hydraulics import PlantState, Valves
from lift_hydraulics.lift_faults import Fault
from lift_hydraulics.lift_params import LiftParams

P = LiftParams()
DT = P.scan_dt_s
NONE: frozenset[Fault] = frozenset()
RAISE, LOWER = Valves(y1=True, y2=True, pump=True), Valves(yn1=True, y2=True, pump=True)
CLAMP, RELEASE = Valves(y2=True, pump=True), Valves(yn2=True, pump=True)
HELD = PlantState(position_m=0.3, clamp_travel=1.0, clamp_pressure_pa=3.5e6, b2_contact=True, x1_reading_m=0.3,
                  p2_reading_pa=3.5e6)


def _run(state: PlantState, valves: Valves, seconds: float, faults=NONE, params: LiftParams = P) -> PlantState:
    for _ in range(int(round(seconds / params.scan_dt_s))):
        state = hydraulics.step(state, valves, faults, params, params.scan_dt_s)
    return state


def _time_to(state: PlantState, valves: Valves, done, limit_s: float = 30.0, params: LiftParams = P) -> float:
    t = 0.0
    while not done(state):
        state = hydraulics.step(state, valves, NONE, params, params.scan_dt_s)
        t += params.scan_dt_s
        assert t < limit_s
    return t


def test_extension_takes_about_9_8_s() -> None:
    # v = Q / A1 = 4e-4 / 7.854e-3 = 0.0509 m/s; 0.5 m / 0.0509 m/s = 9.82 s (plus < 10 ms of pressure build-up)
    assert P.main.extend_speed_m_s == pytest.approx(0.0509, abs=1e-4)
    t = _time_to(PlantState(), RAISE, lambda s: s.position_m >= P.stroke_m)
    assert t == pytest.approx(P.main.extend_s, abs=0.02)


def test_retraction_takes_about_7_4_s_at_any_load() -> None:
    # The counterbalance valve meters the load to the pump flow: v = Q / A2 = 0.0679 m/s whatever the load:
    # the empty platform, the 250 kg workpiece, and the 4000 kg overload.
    for params, faults in ((replace(P, load_kg=0.0), NONE), (P, NONE), (P, frozenset({Fault.OVERLOAD}))):
        s, t = PlantState(position_m=P.stroke_m), 0.0
        while s.position_m > 0.0:
            s = hydraulics.step(s, LOWER, faults, params, DT)
            t += DT
        assert t == pytest.approx(P.main.retract_s, abs=0.05), (params.load_kg, faults)


def test_raising_pressure_follows_the_load() -> None:
    # p1 = (m g / eta + p2 A2) / A1 = (250 * 9.80665 / 0.93 + 0.4e6 * 5.8905e-3) / 7.854e-3 = 0.636 MPa
    s = _run(PlantState(), RAISE, 1.0)
    assert s.line_pressure_pa == pytest.approx(0.636e6, rel=0.005)
    assert s.lift_pressure_pa == s.line_pressure_pa
    lighter = _run(PlantState(), RAISE, 1.0, params=replace(P, load_kg=100.0))
    assert lighter.lift_pressure_pa == pytest.approx(
        (100 * design.GRAVITY_M_S2 / 0.93 + 0.4e6 * P.main.annulus_area_m2) / P.main.piston_area_m2)


def test_line_pressure_is_a_first_order_lag_not_a_jump() -> None:
    # Stalled (overload), the line rises as p = p_relief (1 - exp(-t / tau)); stopped, it decays as p0 exp(-t / tau).
    s = PlantState()
    for k in range(1, 11):
        s = hydraulics.step(s, RAISE, frozenset({Fault.OVERLOAD}), P, DT)
        assert s.line_pressure_pa == pytest.approx(P.relief_pressure_pa * (1 - math.exp(-k * DT / P.line_tau_s)))
    p0 = s.line_pressure_pa
    s = _run(s, Valves(y2=True, pump=True), 0.05)
    assert s.line_pressure_pa == pytest.approx(p0 * math.exp(-0.05 / P.line_tau_s))


def test_motion_starts_once_the_line_reaches_the_load_pressure() -> None:
    # 0.636 MPa of 4.5 MPa: t = -tau ln(1 - 0.636/4.5) = 7.6 ms < one 10 ms scan with tau = 50 ms; with
    # tau = 0.5 s it is 76 ms, so the first 7 scans do not move.
    slow = replace(P, line_tau_s=0.5, stall_time_s=1.2)  # the slow line needs a longer stall time
    rise_s = design.lag_time(0.0, slow.relief_pressure_pa, slow.raise_pressure_pa, slow.line_tau_s)
    s = _run(PlantState(), RAISE, math.floor(rise_s / DT) * DT, params=slow)
    assert s.position_m == 0.0
    s = hydraulics.step(s, RAISE, NONE, slow, DT)
    assert s.position_m > 0.0


def test_lowering_line_pressure_is_the_counterbalance_pilot_pressure() -> None:
    # p2 = (p_set - m g / A1) / (A2/A1 + R) = (7e6 - 0.312 MPa) / (0.75 + 3) = 1.783 MPa
    s = _run(HELD, LOWER, 0.5)
    assert s.line_pressure_pa == pytest.approx(1.7834e6, rel=1e-4)
    assert s.position_m < HELD.position_m


def test_overload_stalls_at_the_relief_pressure() -> None:
    # 4000 kg needs (39.2 kN / 0.93 + 0.4 MPa A2) / A1 = 5.67 MPa > 4.5 MPa; the stall load is 3128 kg
    s = _run(PlantState(), RAISE, 2.0, faults=frozenset({Fault.OVERLOAD}))
    assert s.position_m == 0.0 and s.velocity_m_s == 0.0
    assert s.line_pressure_pa == pytest.approx(P.relief_pressure_pa, rel=1e-6)
    assert P.overload_kg > design.stall_load(P.relief_pressure_pa, P.back_pressure_pa, P.bore_m, P.rod_m, P.efficiency)


def test_end_of_stroke_goes_over_relief() -> None:
    s = _run(PlantState(position_m=P.stroke_m), RAISE, 0.5)
    assert s.position_m == P.stroke_m
    assert s.line_pressure_pa == pytest.approx(P.relief_pressure_pa, rel=1e-3)


@pytest.mark.parametrize(("valves", "faults"), [
    (Valves(y2=True, pump=True), NONE),
    (RAISE, frozenset({Fault.SUPPLY_PRESSURE_LOSS})),
    (LOWER, frozenset({Fault.SUPPLY_PRESSURE_LOSS})),
    (LOWER, frozenset({Fault.POWER_LOSS})),
    (Valves(yn1=True, y2=True), NONE),  # lowering needs the pump's pilot pressure
], ids=["valves_centred", "raise_no_supply", "lower_no_supply", "lower_no_power", "lower_no_pump"])
def test_counterbalance_valve_holds_the_load_with_drift_only(valves: Valves, faults) -> None:
    s = _run(HELD, valves, 10.0, faults=faults)
    # 10 s at 1e-6 m/s: 10 um down
    assert HELD.position_m - s.position_m == pytest.approx(10.0 * P.check_valve_drift_m_s, rel=1e-6)


def test_clamps_stroke_with_no_pressure_then_build_as_a_first_order_lag() -> None:
    # travel 0.05 m at Q/(4 A) = 4e-5 / (4 * 3.1416e-4) = 0.0318 m/s -> 1.571 s; then p = ps (1 - exp(-t/tau))
    assert P.clamps.extend_s == pytest.approx(1.571, abs=0.001)
    s = PlantState()
    steps = math.ceil(P.clamps.extend_s / DT - 1e-9)
    for _ in range(steps):
        s = hydraulics.step(s, CLAMP, NONE, P, DT)
        assert s.clamp_pressure_pa == 0.0  # stroking freely
    assert s.clamp_travel == 1.0
    s = _run(s, CLAMP, P.clamp_tau_s)
    assert s.clamp_pressure_pa == pytest.approx(P.clamp_supply_pressure_pa * (1 - math.exp(-1.0)), rel=1e-6)


def test_clamp_force_and_hold() -> None:
    # mu p A n = 0.8 * 3.5e6 * 3.1416e-4 * 4 = 3519 N >= 250 kg * g = 2452 N; holding needs 2.439 MPa
    assert design.clamp_force(3.5e6, P.clamp_bore_m, P.clamp_count, P.clamp_friction) == pytest.approx(3518.6, abs=0.1)
    assert P.clamp_hold_pressure_pa == pytest.approx(250 * design.GRAVITY_M_S2 / (0.8 * math.pi * 0.01**2 * 4))
    at = replace(HELD, clamp_pressure_pa=P.clamp_hold_pressure_pa)
    assert hydraulics.clamps_hold(at, P)
    assert not hydraulics.clamps_hold(replace(at, clamp_pressure_pa=P.clamp_hold_pressure_pa * 0.999), P)
    assert not hydraulics.clamps_hold(replace(HELD, clamp_travel=0.99), P)


@pytest.mark.parametrize(("valves", "faults"), [
    (Valves(), NONE),
    (Valves(yn2=True), NONE),  # release coil without the pump: nothing pilots the checks
    (RELEASE, frozenset({Fault.SUPPLY_PRESSURE_LOSS})),
    (RELEASE, frozenset({Fault.POWER_LOSS})),
    (CLAMP, frozenset({Fault.Y2_COIL_OPEN})),  # the dead Y2 coil: valve centred, checks shut
], ids=["all_off", "release_no_pump", "release_no_supply", "release_no_power", "y2_coil_open"])
def test_pilot_checks_lock_the_clamps_without_a_pressurised_release_line(valves: Valves, faults) -> None:
    s = _run(HELD, valves, 5.0, faults=faults)
    assert s.clamp_pressure_pa == HELD.clamp_pressure_pa and s.clamp_travel == 1.0
    assert hydraulics.clamps_hold(s, P)


def test_a_dead_y2_coil_stops_a_clamp_stroke_where_it_is() -> None:
    half = PlantState(clamp_travel=0.5)
    s = _run(half, CLAMP, 2.0, faults=frozenset({Fault.Y2_COIL_OPEN}))
    assert s.clamp_travel == 0.5


def test_release_vents_first_then_retracts() -> None:
    # The release side (3.5 MPa on A2 = 0.75 A) out-pushes the clamp side below 3.5 * 0.75 = 2.625 MPa:
    # venting at tau = 0.1 s takes 0.1 ln(3.5/2.625) = 28.8 ms, then the 50 mm stroke at Q/(4 A2) takes 1.178 s.
    assert P.clamp_retract_pressure_pa == pytest.approx(2.625e6)
    s = hydraulics.step(HELD, RELEASE, NONE, P, DT)
    assert s.clamp_travel == 1.0 and s.clamp_pressure_pa == pytest.approx(3.5e6 * math.exp(-DT / P.clamp_tau_s))
    t = _time_to(HELD, RELEASE, lambda st: st.clamp_travel <= 0.0)
    assert t == pytest.approx(P.release_s, abs=2 * DT)
    assert not hydraulics.clamps_hold(_run(HELD, RELEASE, 0.05), P)  # retracting from 29 ms on


def test_clamp_leak_sags_below_b2_reset_at_the_leak_time_constant() -> None:
    # fed pressure sags towards 0.5 * 3.5 = 1.75 MPa as p = 1.75 + (3.5 - 1.75) exp(-t / 5 s)
    s = _run(HELD, CLAMP, 2.0, faults=frozenset({Fault.CLAMP_LEAK}))
    assert s.clamp_pressure_pa == pytest.approx(1.75e6 + 1.75e6 * math.exp(-2.0 / P.clamp_leak_tau_s), rel=1e-6)
    s = _run(HELD, CLAMP, 30.0, faults=frozenset({Fault.CLAMP_LEAK}))
    assert s.clamp_pressure_pa == pytest.approx(1.75e6 + 1.75e6 * math.exp(-30.0 / P.clamp_leak_tau_s), rel=1e-6)
    assert not s.b2_contact
    assert not hydraulics.clamps_hold(s, P)  # below the 2.44 MPa the load needs


def test_b2_hysteresis_between_reset_and_set_points() -> None:
    between = (P.b2_reset_pa + P.b2_set_pa) / 2
    made = hydraulics.step(replace(HELD, clamp_pressure_pa=P.b2_set_pa, b2_contact=False), CLAMP, NONE, P, DT)
    assert made.b2_contact
    for contact in (True, False):  # between the points the switch keeps its state
        s = replace(HELD, clamp_pressure_pa=between, b2_contact=contact)
        locked = hydraulics.step(s, Valves(), NONE, P, DT)
        assert locked.b2_contact is contact


def test_a1_is_made_at_or_below_1_mm() -> None:
    assert hydraulics.sensors(PlantState(position_m=0.001), NONE, P).a1
    assert not hydraulics.sensors(PlantState(position_m=0.0011), NONE, P).a1


@pytest.mark.parametrize(("fault", "b2", "a1"), [
    (Fault.B2_STUCK_OPEN, False, None), (Fault.B2_STUCK_CLOSED, True, None),
    (Fault.A1_STUCK_OPEN, None, False), (Fault.A1_STUCK_CLOSED, None, True),
])
def test_stuck_switch_faults(fault: Fault, b2: bool | None, a1: bool | None) -> None:
    for state in (PlantState(), HELD):
        read = hydraulics.sensors(state, frozenset({fault}), P)
        assert read.b2 is (state.b2_contact if b2 is None else b2)
        assert read.a1 is ((state.position_m <= P.a1_made_below_m) if a1 is None else a1)


def test_b2_chatter_toggles_every_scan() -> None:
    s, readings = HELD, []
    for _ in range(4):
        readings.append(hydraulics.sensors(s, frozenset({Fault.B2_CHATTER}), P).b2)
        s = hydraulics.step(s, CLAMP, frozenset({Fault.B2_CHATTER}), P, DT)
    assert readings == [False, True, False, True]


def test_transducers_read_the_plant_and_freeze_with_their_fault() -> None:
    s = _run(HELD, RAISE, 0.5)
    assert hydraulics.sensors(s, NONE, P).x1_m == s.position_m
    frozen = _run(s, RAISE, 0.5, faults=frozenset({Fault.X1_FROZEN}))
    assert frozen.position_m > s.position_m and hydraulics.sensors(frozen, NONE, P).x1_m == s.position_m
    vented = _run(HELD, RELEASE, 0.5, faults=frozenset({Fault.P2_FROZEN}))
    assert vented.clamp_pressure_pa == 0.0 and hydraulics.sensors(vented, NONE, P).p2_pa == HELD.clamp_pressure_pa
