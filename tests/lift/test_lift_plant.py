"""Cylinder physics: stroke times from Q/A, stall at relief, check-valve holding, clamp lag, switches."""

from __future__ import annotations

import math
from dataclasses import replace

import pytest

from lift_hydraulics import hydraulics
from lift_hydraulics.lift_faults import Fault
from lift_hydraulics.lift_params import LiftParams
from lift_hydraulics.hydraulics import PlantState, Valves

P = LiftParams()
DT = P.scan_dt_s
NONE: frozenset[Fault] = frozenset()


def _run(state: PlantState, valves: Valves, seconds: float, faults=NONE, params: LiftParams = P) -> PlantState:
    for _ in range(int(round(seconds / params.scan_dt_s))):
        state = hydraulics.step(state, valves, faults, params, params.scan_dt_s)
    return state


def _time_to(state: PlantState, valves: Valves, done, limit_s: float = 30.0) -> float:
    t = 0.0
    while not done(state):
        state = hydraulics.step(state, valves, NONE, P, DT)
        t += DT
        assert t < limit_s
    return t


def test_extension_takes_about_9_8_s() -> None:
    # v = Q / A1 = 4e-4 / 7.854e-3 = 0.0509 m/s; 0.5 m / 0.0509 m/s = 9.82 s
    assert P.raise_speed_m_s == pytest.approx(0.051, abs=0.001)
    t = _time_to(PlantState(), Valves(y1=True), lambda s: s.position_m >= P.stroke_m)
    assert t == pytest.approx(9.8, abs=0.05)


def test_retraction_takes_about_7_4_s() -> None:
    # v = Q / A2 = 4e-4 / 5.8905e-3 = 0.0679 m/s; 0.5 m / 0.0679 m/s = 7.36 s
    top = PlantState(position_m=P.stroke_m)
    t = _time_to(top, Valves(yn1=True), lambda s: s.position_m <= 0.0)
    assert t == pytest.approx(7.36, abs=0.05)


def test_raising_pressure_follows_the_load() -> None:
    # p1 = (m g / eta + p2 A2) / A1 = (250 * 9.80665 / 0.93 + 0.4e6 * 5.8905e-3) / 7.854e-3 = 0.636 MPa
    s = _run(PlantState(), Valves(y1=True), 1.0)
    assert s.lift_pressure_pa == pytest.approx(0.636e6, rel=0.005)
    heavier = _run(PlantState(), Valves(y1=True), 1.0, params=replace(P, load_kg=1000.0))
    assert heavier.lift_pressure_pa > s.lift_pressure_pa


def test_overload_stalls_at_the_relief_pressure() -> None:
    s = _run(PlantState(), Valves(y1=True), 2.0, faults=frozenset({Fault.OVERLOAD}))
    assert s.position_m == 0.0
    assert s.velocity_m_s == 0.0
    assert s.lift_pressure_pa == P.relief_pressure_pa


def test_end_of_stroke_goes_over_relief() -> None:
    s = _run(PlantState(position_m=P.stroke_m), Valves(y1=True), 0.5)
    assert s.position_m == P.stroke_m
    assert s.lift_pressure_pa == P.relief_pressure_pa


@pytest.mark.parametrize("faults", [NONE, frozenset({Fault.SUPPLY_PRESSURE_LOSS}), frozenset({Fault.POWER_LOSS})],
                         ids=["valves_off", "supply_lost", "power_lost"])
def test_check_valve_holds_the_load_with_drift_only(faults) -> None:
    up = PlantState(position_m=0.3)
    coils = Valves(y1=True) if faults else Valves()  # a raise coil without supply or power moves nothing
    s = _run(up, coils, 10.0, faults=faults)
    # 10 s at 1e-6 m/s drift: 10 um down
    assert up.position_m - s.position_m == pytest.approx(10.0 * P.check_valve_drift_m_s, rel=1e-6)


def test_lowering_without_supply_does_not_move() -> None:
    s = _run(PlantState(position_m=0.3), Valves(yn1=True), 1.0, faults=frozenset({Fault.SUPPLY_PRESSURE_LOSS}))
    assert s.position_m == pytest.approx(0.3, abs=2e-6)


def test_clamp_strokes_then_pressure_builds_as_first_order_lag() -> None:
    # travel 0.05 m at Q/(4 A) = 4e-5 / (4 * 3.1416e-4) = 0.0318 m/s -> 1.57 s; then p = ps (1 - e^(-t/tau))
    travel_s = P.clamp_travel_m / P.clamp_speed_m_s
    assert travel_s == pytest.approx(1.57, abs=0.01)
    s = _run(PlantState(), Valves(y2=True), travel_s + 0.005)
    assert s.clamp_travel == 1.0
    start = s.clamp_pressure_pa
    s = _run(s, Valves(y2=True), P.clamp_tau_s)
    expected = P.clamp_supply_pressure_pa + (start - P.clamp_supply_pressure_pa) * math.exp(-1.0)
    assert s.clamp_pressure_pa == pytest.approx(expected, rel=1e-6)
    assert hydraulics.clamped(s, P)


@pytest.mark.parametrize("faults", [frozenset({Fault.SUPPLY_PRESSURE_LOSS}), frozenset({Fault.POWER_LOSS})],
                         ids=["supply_lost", "power_lost"])
def test_clamps_stay_locked_without_supply_even_with_y2_off(faults) -> None:
    held = PlantState(clamp_travel=1.0, clamp_pressure_pa=3.5e6, b2_contact=True)
    s = _run(held, Valves(y2=False), 5.0, faults=faults)
    assert s.clamp_pressure_pa == 3.5e6
    assert hydraulics.clamped(s, P)


def test_y2_off_with_supply_releases() -> None:
    held = PlantState(clamp_travel=1.0, clamp_pressure_pa=3.5e6, b2_contact=True)
    s = _run(held, Valves(), 1.0)
    assert not hydraulics.clamped(s, P)


def test_clamp_leak_settles_below_b2_reset_but_still_holds() -> None:
    s = _run(PlantState(clamp_travel=1.0, clamp_pressure_pa=3.5e6, b2_contact=True), Valves(y2=True), 2.0,
             faults=frozenset({Fault.CLAMP_LEAK}))
    assert s.clamp_pressure_pa == pytest.approx(0.5 * 3.5e6, rel=1e-3)
    assert not s.b2_contact
    assert hydraulics.clamped(s, P)


def test_b2_hysteresis_between_reset_and_set_points() -> None:
    between = (P.b2_reset_pa + P.b2_set_pa) / 2
    made = hydraulics.step(PlantState(clamp_travel=1.0, clamp_pressure_pa=P.b2_set_pa, b2_contact=False),
                      Valves(y2=True), NONE, P, DT)
    assert made.b2_contact
    for contact in (True, False):  # between the points the switch keeps its state
        s = PlantState(clamp_travel=1.0, clamp_pressure_pa=between, b2_contact=contact)
        locked = hydraulics.step(s, Valves(y2=True), frozenset({Fault.SUPPLY_PRESSURE_LOSS}), P, DT)
        assert locked.b2_contact is contact


def test_a1_is_made_at_or_below_1_mm() -> None:
    assert hydraulics.sensors(PlantState(position_m=0.001), NONE, P).a1
    assert not hydraulics.sensors(PlantState(position_m=0.0011), NONE, P).a1


@pytest.mark.parametrize(
    ("fault", "b2", "a1"),
    [(Fault.B2_STUCK_OPEN, False, True), (Fault.B2_STUCK_CLOSED, True, True),
     (Fault.A1_STUCK_OPEN, None, False), (Fault.A1_STUCK_CLOSED, None, True)],
)
def test_stuck_sensor_faults(fault: Fault, b2: bool | None, a1: bool) -> None:
    for state in (PlantState(), PlantState(position_m=0.2, clamp_pressure_pa=3.5e6, b2_contact=True)):
        read = hydraulics.sensors(state, frozenset({fault}), P)
        assert read.a1 is (a1 if fault.value.startswith("a1") else (state.position_m <= 0.001))
        if b2 is not None:
            assert read.b2 is b2


def test_b2_chatter_toggles_every_scan() -> None:
    s = PlantState(clamp_travel=1.0, clamp_pressure_pa=3.5e6, b2_contact=True)
    readings = []
    for _ in range(4):
        readings.append(hydraulics.sensors(s, frozenset({Fault.B2_CHATTER}), P).b2)
        s = hydraulics.step(s, Valves(y2=True), frozenset({Fault.B2_CHATTER}), P, DT)
    assert readings == [False, True, False, True]
