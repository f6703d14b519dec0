"""One test per shipped scenario, asserting the outcome its comment states; the lift-scenario and design-report CLIs.

Every scenario runs through :func:`lift_hydraulics.scenario.run`, which checks the invariants of
:mod:`lift_hydraulics.invariants` on the plant's physical state in every scan: each test below
is also the proof that they hold on that scenario.
"""

from __future__ import annotations

import functools
import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

import lift_hydraulics
from lift_hydraulics import cli_design, cli_scenario, interlock
from lift_hydraulics.emulator import JSON_FIELDS, ScanRecord
from lift_hydraulics.errors import ScenarioError
from lift_hydraulics.interlock import Event, Mode, Rule
from lift_hydraulics.invariants import InvariantError
from lift_hydraulics.lift_params import LiftParams
from lift_hydraulics.scenario import load_scenario, parse_scenario, run

SCENARIOS = Path(lift_hydraulics.__file__).parent / "scenarios"
P = LiftParams()
OFF = dict(y1=False, yn1=False, y2=False, yn2=False, pump=False)
HAZARDS = {"b2_stuck_closed_while_clamping", "release_in_air", "wide_home_band", "estop_while_clamping",
           "power_return_while_clamping", "y2_coil_open", "stall_mid_stroke", "b2_lost_at_height", "clamp_leak_partial",
           "supply_return_while_clamping", "clamp_leak_estop_at_height"}


@functools.lru_cache(maxsize=None)
def records(name: str) -> tuple[ScanRecord, ...]:
    return tuple(run(load_scenario(SCENARIOS / f"{name}.yaml")))


def at(recs, t: float) -> ScanRecord:
    return min(recs, key=lambda r: abs(r.t - t))


def between(recs, t0: float, t1: float) -> list[ScanRecord]:
    return [r for r in recs if t0 - 1e-9 <= r.t < t1 - 1e-9]


def refusals(recs) -> list[str]:
    return [r.refused for r in recs if r.refused]


def first(recs, predicate) -> ScanRecord:
    return next(r for r in recs if predicate(r))


def drives_nothing(r: ScanRecord) -> bool:
    return not (r.y1 or r.yn1 or r.y2 or r.yn2 or r.pump)


def assert_clamps_open_only_at_home(recs) -> None:
    for a, b in zip(recs, recs[1:]):
        if b.clamp_travel < a.clamp_travel:
            assert a.position_m <= P.release_safe_height_m, f"clamps opened at {a.position_m} m, t={a.t}"


def test_every_shipped_scenario_has_a_test_and_states_its_outcome() -> None:
    shipped = {p.stem for p in SCENARIOS.glob("*.yaml")}
    tested = {name.removeprefix("test_scenario_") for name in globals() if name.startswith("test_scenario_")}
    assert shipped == tested
    for path in SCENARIOS.glob("*.yaml"):
        text = path.read_text()
        assert "Expected:" in text
        assert ("Hazard" in text) == (path.stem in HAZARDS), path.stem


def test_scenario_normal_cycle() -> None:
    recs = records("normal_cycle")
    confirmed = first(recs, lambda r: r.state == "CLAMPED")
    # clamp at 0.5 s + 1.571 s stroke + 0.246 s to the 3.2 MPa set point + 0.1 s on-delay = 2.42 s
    assert confirmed.t == pytest.approx(0.5 + P.clamps.extend_s + P.clamp_build_s + P.b2_on_delay_s, abs=0.02)
    assert all(r.clamped for r in recs if r.t >= confirmed.t and r.state != "UNCLAMPED" and r.state != "RELEASING")
    assert max(r.position_m for r in recs) == pytest.approx(7.0 * P.main.extend_speed_m_s, abs=0.002)
    home = first(recs, lambda r: r.t > 14.0 and r.state == "CLAMPED")
    assert home.a1 and home.x1_m <= P.a1_made_below_m + P.x1_tolerance_m
    assert recs[-1].state == "UNCLAMPED" and recs[-1].clamp_travel == 0.0 and not recs[-1].clamped
    assert refusals(recs) == [] and all(r.fault is None for r in recs)
    assert_clamps_open_only_at_home(recs)


def test_scenario_b2_stuck_closed() -> None:
    recs = records("b2_stuck_closed")
    assert recs[0].state == "FAULT" and recs[0].fault == "B2 made while clamps released (switch stuck closed?)"
    # a clamp leaves FAULT only to feed a hold lost with the load up (FAULT_HOLD); here its guard refuses it
    assert at(recs, 0.5).refused == ("clamp refused: the clamps are not losing their hold with the load up (a fault "
                                     "latched; reset required)")
    assert at(recs, 0.5).state == "FAULT" and at(recs, 0.5).fault.startswith("B2 made while clamps released")
    assert at(recs, 3.0).refused.startswith("raise refused: fault latched")
    assert all(drives_nothing(r) and r.position_m == 0.0 for r in recs)


def test_scenario_b2_stuck_closed_while_clamping() -> None:
    recs = records("b2_stuck_closed_while_clamping")
    hit = at(recs, 0.6)
    assert hit.state == "FAULT" and drives_nothing(hit)
    assert hit.fault == "B2 made 0.10 s after clamping began, sooner than the shortest clamp stroke 1.57 s"
    stopped = at(recs, 0.61).clamp_travel
    assert 0.0 < stopped < 0.1 and all(r.clamp_travel == stopped for r in between(recs, 0.61, 2.5))
    assert at(recs, 0.7).refused.startswith("raise refused: fault latched")
    assert not any(r.y1 for r in recs) and all(r.position_m == 0.0 and not r.clamped for r in recs)
    assert at(recs, 2.01).fault.startswith("clamp channels disagree: B2 made, P2 0.00 MPa")
    final = recs[-1]
    assert final.state == "FAULT" and final.fault.startswith("release watchdog: B2 still made")
    assert final.clamp_travel == 0.0


def test_scenario_b2_stuck_closed_at_contact() -> None:
    recs = records("b2_stuck_closed_at_contact")
    healthy = records("normal_cycle")
    confirmed = first(recs, lambda r: r.state == "CLAMPED")
    assert confirmed.t == first(healthy, lambda r: r.state == "CLAMPED").t  # P2 decides, as with a healthy B2
    assert at(recs, 2.1).b2 and not at(recs, 2.1).clamped  # B2 already made, the clamps not yet holding
    assert confirmed.clamped and all(r.clamped for r in between(recs, confirmed.t, 16.0))
    assert max(r.position_m for r in recs) > 0.2
    fault = first(recs, lambda r: r.state == "FAULT")
    assert 16.0 < fault.t < 16.5 and fault.fault.startswith("clamp channels disagree: B2 made")
    assert fault.position_m <= P.release_safe_height_m


def test_scenario_release_in_air() -> None:
    recs = records("release_in_air")
    lost = first(recs, lambda r: r.state == "FAULT")
    assert lost.t == pytest.approx(7.01, abs=1e-6) and lost.monitor == "supply_lost"
    assert lost.fault == ("supply lost: the pump delivered nothing (B1 open) while holding; it is cancelled, and "
                          "nothing moves until a reset and a new command")
    assert at(recs, 8.0).refused.startswith("lower refused: fault latched (supply lost")
    assert not any(r.yn1 for r in recs)
    held = between(recs, 6.0, 20.0)
    assert max(r.position_m for r in held) - min(r.position_m for r in held) < 14.0 * P.check_valve_drift_m_s + 1e-9
    assert all(r.clamped and r.position_m > 0.15 for r in held)
    assert at(recs, 14.01).fault == "home channels disagree: A1 made, transducer 0.153 m, for 0.20 s or longer"
    assert at(recs, 17.0).refused == "release refused: lift not at home (transducer reads 0.153 m)"
    assert not any(r.yn2 for r in recs)
    assert_clamps_open_only_at_home(recs)


def test_scenario_wide_home_band() -> None:
    recs = records("wide_home_band")
    params = load_scenario(SCENARIOS / "wide_home_band.yaml").params
    assert params.x1_tolerance_m == 0.005 and params.home_discrepancy_s == 0.5  # both at the top of their ranges
    fault = first(recs, lambda r: r.state == "FAULT")
    left = first(recs, lambda r: r.x1_m > P.a1_made_below_m + 0.005)  # the transducer leaves A1 + tolerance
    assert fault.t == pytest.approx(left.t + 0.5, abs=0.011) and fault.fault.startswith("home channels disagree")
    assert at(recs, 6.0).refused.startswith("release refused: fault latched (home channels disagree")
    stopped = first(recs, lambda r: r.t > 9.0 and r.state == "CLAMPED")
    assert stopped.position_m <= P.a1_made_below_m + 0.005 + 1e-9
    assert at(recs, 14.0).refused == ("release refused: lift not at home (home channels disagreed; both must read "
                                      "not-home before home counts again)")
    assert all(r.clamp_travel == 1.0 for r in recs if r.t >= 2.1)


def test_scenario_estop() -> None:
    recs = records("estop")
    hit = at(recs, 5.0)
    assert hit.state == "ESTOP" and drives_nothing(hit)
    assert hit.refused == "reset refused: ESTOP latched in this scan; reset again"
    assert at(recs, 6.0).refused == "reset refused: E-stop still pressed"
    still = between(recs, 5.0, 10.0)
    assert all(drives_nothing(r) and r.clamped for r in still)
    assert max(r.position_m for r in still) - min(r.position_m for r in still) < 5.0 * P.check_valve_drift_m_s + 1e-9
    assert at(recs, 8.0).state == "HELD"
    assert recs[-1].state == "UNCLAMPED" and recs[-1].a1
    assert_clamps_open_only_at_home(recs)


def test_scenario_estop_while_clamping() -> None:
    recs = records("estop_while_clamping")
    hit = at(recs, 1.0)
    assert hit.state == "ESTOP" and drives_nothing(hit)
    travel = at(recs, 1.01).clamp_travel
    # 0.5 s of stroke at 0.0318 m/s over 50 mm: 32 % closed, and not one scan more
    assert travel == pytest.approx(0.5 / P.clamps.extend_s, abs=0.01)
    assert all(r.clamp_travel == travel and drives_nothing(r) for r in between(recs, 1.01, 5.0))
    assert at(recs, 3.0).state == "HELD"
    assert at(recs, 5.5).clamp_travel > travel  # the new clamp command, and only it, moves them
    assert first(recs, lambda r: r.t > 5.0 and r.state == "CLAMPED").clamped
    assert recs[-1].state == "UNCLAMPED"


def test_scenario_power_loss() -> None:
    recs = records("power_loss")
    off = [r for r in recs if r.state == "POWER_OFF"]
    assert off[0].t == pytest.approx(5.0) and all(drives_nothing(r) and r.clamped for r in off)
    assert off[-1].position_m == pytest.approx(off[0].position_m, abs=3.0 * P.check_valve_drift_m_s + 1e-9)
    back = between(recs, 8.0, 11.0)
    assert at(recs, 8.0).state == "POWER_RESTORED" and all(drives_nothing(r) for r in back)
    assert at(recs, 9.0).refused == "raise refused: power returned; reset required"
    assert at(recs, 10.0).state == "HELD"
    assert recs[-1].state == "UNCLAMPED" and recs[-1].a1
    assert_clamps_open_only_at_home(recs)


def test_scenario_power_return_while_clamping() -> None:
    recs = records("power_return_while_clamping")
    travel = at(recs, 1.01).clamp_travel
    assert travel == pytest.approx(0.5 / P.clamps.extend_s, abs=0.01)
    assert at(recs, 2.0).state == "POWER_RESTORED" and at(recs, 4.0).state == "HELD"
    assert all(r.clamp_travel == travel and drives_nothing(r) for r in between(recs, 1.01, 5.0))
    assert recs[-1].state == "CLAMPED" and recs[-1].clamped


def test_scenario_y2_coil_open() -> None:
    recs = records("y2_coil_open")
    assert all(r.clamped for r in between(recs, 3.0, 12.0))
    assert at(recs, 6.0).y2 and at(recs, 6.0).clamp_pressure_pa == pytest.approx(P.clamp_supply_pressure_pa, rel=1e-3)
    assert max(r.position_m for r in recs) > 0.2
    released = first(recs, lambda r: r.t > 12.0 and r.state == "UNCLAMPED")
    assert released.clamp_travel == 0.0 and released.position_m <= P.release_safe_height_m
    fault = recs[-1]
    assert fault.state == "FAULT" and fault.fault.startswith("clamp watchdog: clamps not confirmed within 3.83 s")
    assert all(r.clamp_travel == 0.0 for r in recs if r.t > 13.5)  # the dead coil moves nothing


def test_scenario_stall_mid_stroke() -> None:
    recs = records("stall_mid_stroke")
    fault = first(recs, lambda r: r.state == "FAULT")
    assert fault.t == pytest.approx(5.5, abs=0.011) and fault.fault.startswith("stall: less than 2 mm")
    assert drives_nothing(fault) and fault.position_m == pytest.approx(2.0 * P.main.extend_speed_m_s, abs=0.002)
    at_relief = [r for r in recs if r.line_pressure_pa > 0.99 * P.relief_pressure_pa]
    assert at_relief and max(r.t for r in at_relief) < 5.5 + 0.011  # Y1 against the relief for under 0.5 s
    assert recs[-1].state == "UNCLAMPED" and recs[-1].a1


def test_scenario_b2_lost_at_height() -> None:
    recs = records("b2_lost_at_height")
    hit = at(recs, 8.0)
    assert hit.state == "FAULT" and hit.fault == "clamp confirmation lost while holding (B2 open)"
    assert drives_nothing(hit)
    # locked, B2 open is the hold monitor's second channel: the hold margin is reported from the next scan
    assert at(recs, 8.01).fault.startswith("clamp hold margin gone: B2 opened with the clamps locked (P2 reads 3.500")
    assert at(recs, 9.0).refused.startswith("lower refused: fault latched (clamp hold margin gone")
    assert at(recs, 10.0).refused.startswith("reset refused: the clamp hold is lost with the load off home")
    assert at(recs, 10.5).state == "FAULT_HOLD" and _fed_holding(at(recs, 10.5))
    # the lowering home needs both channels to show the hold: B2 open, it is refused
    refused = at(recs, 12.0)
    assert refused.state == "FAULT_HOLD" and refused.refused.startswith("lower refused: P2 reads 3.500 MPa, B2 open")
    assert not any(r.yn1 for r in recs) and recs[-1].state == "FAULT_HOLD" and _fed_holding(recs[-1])
    assert all(r.clamped and r.position_m > 0.15 for r in recs if r.t >= 6.0)


def test_scenario_raise_and_lower_together() -> None:
    recs = records("raise_and_lower_together")
    hit = at(recs, 5.0)
    assert hit.refused == "lower refused: raise is held; raise and lower together are refused"
    assert hit.state == "CLAMPED" and not hit.y1 and not hit.yn1
    assert all(r.state == "CLAMPED" for r in between(recs, 5.0, 7.0))
    assert at(recs, 7.0).state == "LOWERING" and recs[-1].state == "UNCLAMPED"


def test_scenario_supply_pressure_loss() -> None:
    recs = records("supply_pressure_loss")
    held = between(recs, 6.0, 12.0)
    assert max(r.position_m for r in held) - min(r.position_m for r in held) < 6.0 * P.check_valve_drift_m_s + 1e-9
    assert all(r.clamped for r in held)
    fault = first(recs, lambda r: r.state == "FAULT")
    assert fault.t == pytest.approx(6.01, abs=1e-6) and fault.fault.startswith("supply lost: the pump delivered "
                                                                              "nothing (B1 open) while raising")
    # the supply's return moves nothing: no coil, no travel, no motion until the reset and the clamp command
    back = between(recs, 9.0, 10.5)
    assert all(drives_nothing(r) and r.clamp_travel == 1.0 for r in back)
    assert max(r.position_m for r in back) - min(r.position_m for r in back) < 2.0 * P.check_valve_drift_m_s + 1e-9
    assert recs[-1].state == "UNCLAMPED" and recs[-1].a1
    assert_clamps_open_only_at_home(recs)


def test_scenario_b2_chatter() -> None:
    recs = records("b2_chatter")
    fault = first(recs, lambda r: r.state == "FAULT")
    assert fault.t == pytest.approx(4.0) and fault.fault == "clamp confirmation lost while raising (B2 open)"
    assert drives_nothing(fault)
    # the next open bounce, locked, reports the hold margin gone, once: bouncing made again does not re-arm it
    reports = [r for r in between(recs, 4.0, 7.0) if r.monitor == "hold_margin" and r.fault != at(recs, r.t - 0.01).fault]
    assert [round(r.t, 2) for r in reports] == [4.02]
    # ... nor clear it: a reset with the load up is refused in every scan, made or open
    assert at(recs, 5.0).refused.startswith("reset refused: the clamp hold is lost with the load off home")
    assert at(recs, 5.5).state == "FAULT_HOLD" and not any(r.yn1 for r in between(recs, 4.0, 8.0))
    # the chatter stopped, both channels show the fed hold: the lowering home, then reset, clamp and release
    assert at(recs, 8.0).state == "FAULT_LOWERING"
    home = first(recs, lambda r: r.t > 8.0 and r.state == "FAULT")
    assert home.a1 and drives_nothing(home) and home.position_m <= P.release_safe_height_m
    assert not any(r.y1 for r in between(recs, 4.0, 20.0))
    assert at(recs, 10.0).state == "HELD" and at(recs, 10.51).state == "CLAMPED"
    assert recs[-1].state == "UNCLAMPED" and recs[-1].a1
    assert_clamps_open_only_at_home(recs)


def test_scenario_b2_stuck_open() -> None:
    recs = records("b2_stuck_open")
    fault = first(recs, lambda r: r.state == "FAULT")
    assert fault.fault.startswith("clamp channels disagree: B2 open, P2") and fault.clamped
    assert at(recs, 3.0).refused.startswith("raise refused: fault latched (clamp channels disagree")
    assert max(r.position_m for r in recs) == 0.0
    assert recs[-1].state == "UNCLAMPED" and recs[-1].clamp_travel == 0.0


def test_scenario_a1_stuck_closed() -> None:
    recs = records("a1_stuck_closed")
    fault = first(recs, lambda r: r.state == "FAULT")
    assert fault.t == pytest.approx(3.22, abs=0.011)
    assert fault.fault == "home channels disagree: A1 made, transducer 0.011 m, for 0.20 s or longer"
    assert at(recs, 7.0).refused == "release refused: lift not at home (transducer reads 0.011 m)"
    assert at(recs, 11.0).refused == ("release refused: lift not at home (home channels disagreed; both must read "
                                      "not-home before home counts again)")
    assert recs[-1].position_m <= P.a1_made_below_m + P.x1_tolerance_m
    assert all(r.clamp_travel == 1.0 for r in recs if r.t >= 2.1)


def test_scenario_a1_stuck_closed_x1_frozen() -> None:
    recs = records("a1_stuck_closed_x1_frozen")
    up = at(recs, 3.5)
    # the short raise (0.4 s, under stall_time_s) lifts the load clamped above the release height, and both home
    # channels still read home: no monitor can tell
    assert P.release_safe_height_m < up.position_m <= 0.4 * P.main.extend_speed_m_s and up.clamped
    assert all(r.a1 and r.x1_m == 0.0 and r.home for r in between(recs, 3.4, 4.0))
    assert all(r.state != "FAULT" for r in between(recs, 0.0, 5.0))
    refused = "release refused: Y1 ran 0.40 s with no measured motion on X1 since the last lowering; lower first"
    assert at(recs, 3.6).refused == refused and at(recs, 3.6).state == "CLAMPED"
    assert at(recs, 4.6).refused == refused and at(recs, 4.6).state == "HELD"
    # the second raise adds to the first: 0.5 s of unmeasured Y1 in all is a stall
    fault = first(recs, lambda r: r.state == "FAULT")
    assert fault.t == pytest.approx(5.0 + P.stall_time_s - 0.4, abs=0.011) and fault.monitor == "stall"
    assert at(recs, 7.0).refused == "raise refused: Y1 ran 0.50 s with no measured motion on X1 (stall); lower first"
    # lowering undoes 0.5 s x (raise speed / lower speed) after the line lag, and ends at home
    done = first(recs, lambda r: r.t > 7.5 and r.state == "CLAMPED")
    assert done.t == pytest.approx(7.5 + P.lower_lag_s + P.stall_time_s * P.main.extend_speed_m_s / P.main.retract_speed_m_s,
                                   abs=0.021)
    assert done.position_m <= P.release_safe_height_m
    assert at(recs, 9.0).state == "RELEASING" and recs[-1].state == "UNCLAMPED"
    assert all(r.clamped for r in recs if 2.5 <= r.t < 9.0)
    assert_clamps_open_only_at_home(recs)


def test_scenario_a1_stuck_open() -> None:
    recs = records("a1_stuck_open")
    fault = first(recs, lambda r: r.state == "FAULT")
    assert fault.fault == "home channels disagree: A1 open, transducer 0.000 m, for 0.20 s or longer"
    assert fault.position_m == 0.0
    assert at(recs, 12.0).refused == "release refused: lift not at home (A1 open)"
    assert all(r.clamped for r in recs if r.t > 3.0)


def test_scenario_overload() -> None:
    recs = records("overload")
    stalled = between(recs, 3.3, 3.5)  # after 6 line time constants
    assert all(r.line_pressure_pa > 0.99 * P.relief_pressure_pa and r.position_m == 0.0 for r in stalled)
    fault = first(recs, lambda r: r.state == "FAULT")
    assert fault.t == pytest.approx(3.5, abs=0.011) and fault.fault.startswith("stall")
    # both home channels failed together would read the same after a raise: the release waits for a lowering
    assert at(recs, 7.0).refused == ("release refused: Y1 ran 0.50 s with no measured motion on X1 since the last "
                                     "lowering; lower first")
    done = first(recs, lambda r: r.t > 7.5 and r.state == "CLAMPED")
    ratio = P.main.extend_speed_m_s / P.main.retract_speed_m_s
    assert done.t == pytest.approx(7.5 + P.lower_lag_s + P.stall_time_s * ratio, abs=0.021)
    assert all(r.position_m == 0.0 for r in recs)
    assert recs[-1].state == "UNCLAMPED" and recs[-1].clamp_travel == 0.0


def test_a_slow_line_needs_a_longer_stall_time_and_at_its_floor_the_overloaded_lift_is_still_released() -> None:
    """``line_tau_s`` at the top of its range: the lowering waits L = 0.268 s for its pilot pressure, so a
    lowering at home (stopped by the stall monitor after S) undoes a stalled raise only with (S - L) 4/3 >= S.
    Just above that floor the overload scenario still ends released at home; the default S is refused."""
    slow = LiftParams(line_tau_s=0.5, stall_time_s=1.2)
    lag = 0.5 * __import__("math").log(4.5e6 / (4.5e6 - slow.lower_pressure_pa(0.0)))  # first-order lag to the pilot
    assert slow.lower_lag_s == pytest.approx(lag) and lag == pytest.approx(0.268, abs=1e-3)
    assert slow.stall_undo_floor_s == pytest.approx(4.0 * lag)
    with pytest.raises(ValueError, match=r"stall_time_s must be between 1\.072 and"):
        LiftParams(line_tau_s=0.5)
    base = LiftParams(line_tau_s=0.5, stall_time_s=round(slow.stall_undo_floor_s + 0.1, 2))
    recs = tuple(run(load_scenario(SCENARIOS / "overload.yaml", base=base)))
    assert first(recs, lambda r: r.state == "FAULT").fault.startswith("stall")
    assert at(recs, 7.0).refused.startswith("release refused: Y1 ran")
    assert all(r.position_m == 0.0 for r in recs)
    assert recs[-1].state == "UNCLAMPED" and recs[-1].clamp_travel == 0.0


def test_a_short_stroke_caps_the_stall_time_by_the_lower_watchdog() -> None:
    """The lower watchdog stops a lowering at home after T = 1.5 full-stroke lowering times: with a 0.05 m
    stroke T = 1.104 s, and a stall time above (T - L) 4/3 = 1.437 s could never be undone."""
    short = LiftParams(stroke_m=0.05, working_height_m=0.04)
    watchdog = 1.5 * 0.05 / short.main.retract_speed_m_s
    assert short.stall_undo_ceiling_s == pytest.approx((watchdog - short.lower_lag_s) * 4.0 / 3.0)
    assert short.stall_undo_ceiling_s == pytest.approx(1.437, abs=1e-3)
    LiftParams(stroke_m=0.05, working_height_m=0.04, stall_time_s=1.43)
    with pytest.raises(ValueError, match=r"lower_timeout_factor = 1\.5, stroke_m = 0\.05.*between 0\.107 and 1\.437"):
        LiftParams(stroke_m=0.05, working_height_m=0.04, stall_time_s=1.5)


def _fed_holding(r: ScanRecord) -> bool:
    return r.y2 and r.pump and not (r.y1 or r.yn2)


def test_scenario_clamp_leak() -> None:
    recs = records("clamp_leak")
    fault = first(recs, lambda r: r.fault is not None)
    # fed pressure sags as 1.75 + 1.75 exp(-t / 5 s) MPa: below 3.35 MPa at t = 5 ln(1.75 / 1.60) = 0.448 s, and
    # the feed monitor latches 0.2 s later (B2 still made: it would open at 2.8 MPa, 2.55 s after the leak began)
    assert fault.t == pytest.approx(5.0 + 5.0 * math.log(1.75 / 1.60) + 0.2, abs=0.015)
    assert fault.fault.startswith("clamp pressure low while fed: P2 3.29 MPa, below 3.35 MPa") and fault.b2
    assert fault.clamped and fault.state == "FAULT_HOLD" and _fed_holding(fault)  # the load up: the feed is kept
    # the lowering home is accepted while both channels show the fed clamps hold (B2 made, P2 at least the need plus
    # its tolerance) and stops in the scan B2 opens (2.8 MPa, 5 ln(1.75 / 1.05) = 2.55 s into the leak)
    assert at(recs, 7.0).state == "FAULT_LOWERING"
    stopped = first(recs, lambda r: r.t > 7.0 and r.state == "FAULT_HOLD")
    assert stopped.t == pytest.approx(5.0 + 5.0 * math.log(1.75 / 1.05), abs=0.015) and not stopped.b2
    assert stopped.clamped and 0.05 < stopped.position_m < fault.position_m
    assert at(recs, 8.0).refused.startswith("lower refused: P2 reads 2.71") and "B2 open" in at(recs, 8.0).refused
    # fed at 1.75 MPa the leak is more than the pump makes up for: the hold margin is reported before the hold goes,
    # and nothing moves unheld
    margin = first(recs, lambda r: r.monitor == "hold_margin")
    lost = first(recs, lambda r: r.t > 5.0 and not r.clamped)
    assert margin.t < lost.t and margin.clamp_pressure_pa > P.clamp_hold_pressure_pa
    assert margin.fault.startswith("clamp hold margin gone: P2 2.68")  # at the fault point, the need x 1.1
    assert first(recs, lambda r: r.warning is not None).t < margin.t  # B2 opening warned first
    assert all(not r.yn1 for r in recs if 5.0 < r.t and not r.clamped)
    # repaired, the feed brings the pressure back: the lowering goes home and the lift settles with the pump off
    assert at(recs, 11.0).refused.startswith("reset refused: fault latched")
    home = first(recs, lambda r: r.t > 13.0 and r.state == "FAULT")
    assert home.a1 and drives_nothing(home) and home.position_m <= P.release_safe_height_m
    assert all(_fed_holding(r) for r in between(recs, fault.t, 13.0))
    assert recs[-1].state == "UNCLAMPED" and recs[-1].a1
    assert_clamps_open_only_at_home(recs)


def test_scenario_clamp_leak_partial() -> None:
    recs = records("clamp_leak_partial")
    fault = first(recs, lambda r: r.fault is not None)
    # fed towards 3.15 MPa at tau = 5 s: below 3.35 MPa after 5 ln(0.35 / 0.2) = 2.80 s, then 0.2 s
    assert fault.t == pytest.approx(10.0 + 5.0 * math.log(0.35 / 0.20) + 0.2, abs=0.015) and fault.t < 15.0
    assert fault.monitor == "clamp_feed" and fault.b2 and fault.clamped and fault.position_m > 0.3
    assert fault.state == "FAULT_HOLD" and all(_fed_holding(r) and r.clamped for r in between(recs, fault.t, 15.0))
    # the E-stop de-energises everything: locked, the leak empties the clamps, reported before the hold goes
    warned = first(recs, lambda r: r.warning is not None)
    margin = first(recs, lambda r: r.monitor == "hold_margin")
    lost = first(recs, lambda r: r.t > 10.0 and not r.clamped)
    assert 15.0 < warned.t <= margin.t < lost.t and margin.clamped  # reported while it still held (B2 opening)
    assert at(recs, 15.0).state == "ESTOP" and all(drives_nothing(r) for r in between(recs, 15.0, 28.0))
    # after the repair the reset acknowledges the E-stop, not the hold fault; a clamp feeds the clamps again
    assert at(recs, 27.0).state == "FAULT" and "the clamp hold is lost with the load off home" in at(recs, 27.0).refused
    assert at(recs, 28.0).state == "FAULT_HOLD" and at(recs, 30.0).state == "FAULT_LOWERING"
    assert all(r.clamped for r in between(recs, 30.0, 36.0))
    home = first(recs, lambda r: r.t > 30.0 and r.state == "FAULT")
    assert home.a1 and drives_nothing(home)
    assert recs[-1].state == "UNCLAMPED" and recs[-1].a1
    assert_clamps_open_only_at_home(recs)


def test_scenario_clamp_leak_estop_at_height() -> None:
    recs = records("clamp_leak_estop_at_height")
    fault = first(recs, lambda r: r.fault is not None)
    assert fault.state == "FAULT_HOLD" and fault.monitor == "clamp_feed" and fault.position_m > 0.3
    assert all(_fed_holding(r) and r.clamped for r in between(recs, fault.t, 14.0))
    # every power loss and the E-stop de-energise everything; a reset with the hold lost up acknowledges only the
    # stop (FAULT), a second is refused, and nothing is driven until a clamp command feeds the clamps again
    for stop, back, reset, clamp in ((14.0, 14.5, 16.5, 17.5), (20.0, 20.3, 22.0, 22.5), (24.0, 24.5, 26.0, 26.5)):
        assert all(drives_nothing(r) for r in between(recs, stop, clamp))
        assert at(recs, reset).state == "FAULT" and "the clamp hold is lost with the load off home" in \
            at(recs, reset).refused
        assert not at(recs, reset).clamped and at(recs, reset).position_m > 0.2  # the hold is lost up: a stop's risk
        assert at(recs, clamp).state == "FAULT_HOLD" and _fed_holding(at(recs, clamp))
    assert at(recs, 17.0).state == "FAULT" and "the fault's cause is present" in at(recs, 17.0).refused
    assert at(recs, 20.0).state == "POWER_OFF" and at(recs, 24.0).state == "ESTOP"
    assert all(r.fault is not None for r in recs if r.position_m > P.release_safe_height_m and not r.clamped)
    # the main cylinder moves only while the clamps hold; home, the lift settles with the pump off
    assert all(r.clamped for r in recs if r.yn1)
    home = first(recs, lambda r: r.t > 27.5 and r.state == "FAULT")
    assert home.a1 and drives_nothing(home)
    assert recs[-1].state == "UNCLAMPED" and recs[-1].a1
    assert_clamps_open_only_at_home(recs)


def test_scenario_supply_return_while_clamping() -> None:
    recs = records("supply_return_while_clamping")
    lost = first(recs, lambda r: r.state == "FAULT")
    assert lost.t == pytest.approx(1.01) and lost.monitor == "supply_lost" and drives_nothing(lost)
    travel = at(recs, 1.01).clamp_travel
    assert travel == pytest.approx(0.5 / P.clamps.extend_s, abs=0.01)  # stopped half-way, and not one scan more
    assert all(r.clamp_travel == travel and drives_nothing(r) for r in between(recs, 1.01, 4.0))  # supply back at 1.5
    assert at(recs, 4.5).clamp_travel > travel and recs[-1].state == "CLAMPED" and recs[-1].clamped


def test_scenario_x1_frozen() -> None:
    recs = records("x1_frozen")
    fault = first(recs, lambda r: r.state == "FAULT")
    assert fault.t == pytest.approx(5.5, abs=0.011) and fault.fault.endswith("while raising (transducer 0.102 m)")
    assert fault.position_m > fault.x1_m  # the load rose on, clamped
    second = first(recs, lambda r: r.t > 10.0 and r.state == "FAULT")
    assert second.t == pytest.approx(10.5, abs=0.011) and "while lowering" in second.fault
    assert all(r.clamped for r in recs if r.t > 3.0)
    assert_clamps_open_only_at_home(recs)


def test_scenario_p2_frozen() -> None:
    recs = records("p2_frozen")
    made = first(recs, lambda r: r.b2)
    fault = first(recs, lambda r: r.state == "FAULT")
    assert fault.t == pytest.approx(made.t + P.clamp_discrepancy_s, abs=0.011)
    assert fault.fault == "clamp channels disagree: B2 made, P2 0.00 MPa, for 0.20 s or longer"
    assert at(recs, 4.0).refused.startswith("raise refused: fault latched")
    assert max(r.position_m for r in recs) == 0.0


def test_the_scenario_runner_catches_a_broken_interlock(monkeypatch: pytest.MonkeyPatch) -> None:
    """Not vacuous: without its home guard a release at height breaks invariant 2 and the run stops."""
    monkeypatch.setitem(interlock.TRANSITIONS, (Mode.CLAMPED, Event.RELEASE), Rule(Mode.RELEASING))
    text = ("duration: 8\nevents:\n  - {t: 0.5, cmd: clamp}\n  - {t: 3.0, cmd: raise}\n  - {t: 4.0, cmd: stop}\n"
            "  - {t: 5.0, cmd: release}\n")
    # the release vents the clamps from 5.00 s, and they start to open once below the retract point (29 ms later)
    with pytest.raises(InvariantError, match="invariant 2 release at home: the clamps opened 0.0509 m up at t = 5.030 s"):
        list(run(parse_scenario(text)))


def test_lift_scenario_cli_prints_one_json_object_per_scan() -> None:
    result = subprocess.run([sys.executable, "-m", "lift_hydraulics.cli_scenario", str(SCENARIOS / "normal_cycle.yaml")],
                            capture_output=True, text=True, check=True)
    lines = [json.loads(line) for line in result.stdout.splitlines()]
    assert len(lines) == 2301  # 23 s at 10 ms, both ends included
    assert list(lines[0]) == list(JSON_FIELDS)
    assert lines[-1]["state"] == "UNCLAMPED" and lines[-1]["t"] == 23.0


def test_lift_scenario_cli_exits_1_on_a_broken_invariant(tmp_path: Path, capsys, monkeypatch) -> None:
    monkeypatch.setitem(interlock.TRANSITIONS, (Mode.CLAMPED, Event.RELEASE), Rule(Mode.RELEASING))
    path = tmp_path / "release_up.yaml"
    path.write_text("duration: 8\nevents:\n  - {t: 0.5, cmd: clamp}\n  - {t: 3.0, cmd: raise}\n"
                    "  - {t: 4.0, cmd: stop}\n  - {t: 5.0, cmd: release}\n")
    assert cli_scenario.main([str(path)]) == 1
    err = capsys.readouterr().err
    assert err.startswith("lift-scenario: invariant 2 release at home") and err.count("\n") == 1


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("duration: 5\nevents:\n  - {t: 1.0, cmd: jump}\n",
         "line 3: event field 'cmd' = 'jump' is not a command: must be one of clamp, release, raise, lower, stop, "
         "estop, reset (or a list of them, pressed together)"),
        ("duration: 5\nevents:\n  - {t: 1.0, cmd: []}\n", "line 3: event field 'cmd' is an empty list"),
        ("duration: 5\nevents:\n  - {t: 1.0, cmd: clamp}\n  - {t: 9.0, cmd: raise}\n",
         "line 4: event field 't' = 9.0 is out of range: must be within [0, duration=5.0]"),
        ("duration: 5\nevents:\n  - {t: 1.0, fault: flat_tyre}\n",
         "line 3: event field 'fault' 'flat_tyre' is not a known fault: must be one of supply_pressure_loss"),
        ("duration: -1\n", "line 1: field 'duration' = -1 is out of range: must be > 0"),
        ("duration: 5\nspeed: 3\n", "line 2: unknown field 'speed': allowed fields are duration, dt, load_kg"),
        ("duration: 5\ndt: 0.5\n", "line 2: parameter 'scan_dt_s' = 0.5 is out of range: must be >= 0.001 and <= 0.1"),
        ("duration: 5\nparams: {home_discrepancy_s: 0.01}\n",
         "line 2: parameters home_discrepancy_s = 0.01, x1_tolerance_m = 0.0005"),
        ("duration: 5\nevents:\n  - {t: 1.0}\n", "line 3: event must have exactly one of 'cmd', 'fault', 'estop'"),
        ("duration: 5\nevents: [\n", "line 3: not valid YAML"),
    ],
)
def test_lift_scenario_bad_input_exits_2_naming_the_line(tmp_path: Path, capsys, text: str, message: str) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    assert cli_scenario.main([str(path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"lift-scenario: error: {path}")
    assert message in err and "Traceback" not in err
    assert err.count("\n") == 1


def test_missing_scenario_file_exits_2(tmp_path: Path, capsys) -> None:
    assert cli_scenario.main([str(tmp_path / "nope.yaml")]) == 2
    assert "cannot read scenario" in capsys.readouterr().err


def test_parse_rejects_a_non_boolean_fault_state() -> None:
    text = "duration: 5\nevents:\n  - {t: 1, fault: overload, active: maybe}\n"
    with pytest.raises(ScenarioError, match=r"line 3: event field 'active' = 'maybe': must be true or false"):
        parse_scenario(text)


def test_design_report_prints_every_figure(capsys) -> None:
    assert cli_design.main([]) == 0
    out = capsys.readouterr().out
    for needle in ("main bore D", "0.09226", "standard 100 mm", "wall thickness S", "0.0007143", "0.0008",
                   "thread safety factor", "41.09", "2.083e+07", "4.265e+07", "1.563e+07", "3.199e+07",
                   "stepper Speed_max", "2.257", "0.0001108", "55.68", "built main push", "2.922e+04",
                   "design input was 23 kN",
                   # the as-built figures the checks rest on
                   "raise speed", "0.05093", "9.817", "lower speed (any load)", "0.06791", "7.363",
                   "stall load", "3128", "pull force at relief", "2.465e+04", "counterbalance pilot, 250 kg",
                   "1.783e+06", "clamp flow Q", "4e-05", "clamp pipe bore", "0.003192", "clamp stroke time", "1.571",
                   "release stroke time", "1.178", "clamp force at supply", "3519", "clamp hold pressure, 250 kg",
                   "2.439e+06"):
        assert needle in out, needle
    assert out.splitlines()[0].split()[:4] == ["quantity", "inputs", "formula", "result"]
