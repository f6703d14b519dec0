"""The audit of issue 27, one scenario per mechanism that failed, judged here on the plant's physical fields by
the test's own reading of them (not the product's invariants): each fails on the code before the issue.

* a partial clamp leak (``clamp_leak_pressure_ratio`` 0.8 and up) hidden while the pump feeds, then exposed by
  an E-stop at height: the hold is lost with nothing reported;
* the unmeasured-raise count missing the scan a power loss cuts short, and crediting a lowering without supply;
* the stall monitor blinded by drift;
* the clamps stroking on by themselves when the supply returns (unexpected start-up);
* (the hostile input is tests/lift_hydraulics/test_lift_hostile_input.py's.)
"""

from __future__ import annotations

import math

import pytest

from lift_hydraulics import interlock
from lift_hydraulics.interlock import Command, Inputs, InterlockConfig, InterlockState, Mode
from lift_hydraulics.lift_params import LiftParams
from lift_hydraulics.scenario import parse_scenario, run

P = LiftParams()
G = 9.80665


def records(text: str) -> list:
    return list(run(parse_scenario(text)))


def force_n(r) -> float:
    """The clamp force on the workpiece, worked out from the record: mu p A n in contact, else nothing."""
    return P.clamp_friction * r.clamp_pressure_pa * math.pi * P.clamp_bore_m ** 2 / 4 * P.clamp_count \
        if r.clamp_travel >= 1.0 else 0.0


def unannounced_hold_losses(recs) -> list:
    """Scans with the load up and the clamps unable to carry it, where no fault was reported so far."""
    reported = False
    bad = []
    for r in recs:
        reported = reported or r.fault is not None
        if r.position_m > P.release_safe_height_m and force_n(r) < P.load_kg * G and not reported:
            bad.append(r)
    return bad


def at(recs, t: float):
    return min(recs, key=lambda r: abs(r.t - t))


RAISE_TO_03 = "  - {t: 0.5, cmd: clamp}\n  - {t: 3.0, cmd: raise}\n  - {t: 9.0, cmd: stop}\n"  # 6 s: 0.306 m


# --- 1. a partial clamp leak is found while the pump still feeds ------------------------------------------
@pytest.mark.parametrize("ratio", [0.8, 0.85, 0.9, 0.92])
def test_a_partial_leak_at_height_is_found_before_the_estop_exposes_it(ratio: float) -> None:
    """The audit's case at 0.9: the fed pressure settles at 3.15 MPa, between B2's points, so B2 and P2 stay
    made; the E-stop at 0.3 m stops the pump and the locked leak empties the clamps 1.3 s later. Now P2 below
    the regulated 3.5 MPa less the 0.15 MPa margin for 0.2 s is a fault while the pump still feeds."""
    recs = records(f"duration: 25\nparams: {{clamp_leak_pressure_ratio: {ratio}}}\nevents:\n{RAISE_TO_03}"
                   "  - {t: 10.0, fault: clamp_leak, active: true}\n  - {t: 15.0, estop: true}\n")
    assert unannounced_hold_losses(recs) == []
    found = next(r for r in recs if r.fault is not None)
    # fed, the pressure sags from 3.5 MPa towards ratio x 3.5 MPa at tau = 5 s: below 3.35 MPa after
    # 5 ln((3.5 - 3.5 r) / (3.35 - 3.5 r)) s, then the feed time
    fed_s = 5.0 * math.log((3.5 - 3.5 * ratio) / (3.35 - 3.5 * ratio))
    assert found.t == pytest.approx(10.0 + fed_s + P.clamp_feed_time_s, abs=0.015)
    assert found.monitor == "clamp_feed" and found.t < 15.0 and found.position_m > 0.3
    assert found.b2  # B2 still made: the switch alone would never have told
    assert not any(r.y1 or r.yn1 for r in recs if r.t >= found.t)


def test_a_leak_beginning_just_before_the_estop_is_reported_before_the_hold_is_gone() -> None:
    """The fed monitor has no time (the leak begins one scan before the E-stop): locked, the hold monitor reports
    the margin gone when B2 opens at its reset point (2.8 MPa, above the need x clamp_hold_factor = 2.68 MPa), with
    the clamps still holding; the report comes before the hold is lost (2.44 MPa)."""
    recs = records(f"duration: 16\nparams: {{clamp_leak_pressure_ratio: 0.9}}\nevents:\n{RAISE_TO_03}"
                   "  - {t: 9.99, fault: clamp_leak, active: true}\n  - {t: 10.0, estop: true}\n")
    assert unannounced_hold_losses(recs) == []
    report = next(r for r in recs if r.fault is not None)
    assert report.state == "ESTOP" and report.monitor == "hold_margin" and not report.b2
    assert force_n(report) >= P.load_kg * G and report.clamp_pressure_pa <= P.b2_reset_pa
    lost = next(r for r in recs if r.t > 10.0 and force_n(r) < P.load_kg * G)
    # locked at tau = 5 s from 3.5 MPa: B2 opens at 5 ln(3.5 / 2.8) = 1.12 s, the hold gone at 1.80 s
    assert report.t == pytest.approx(10.0 + 5.0 * math.log(3.5e6 / P.b2_reset_pa), abs=0.015)
    assert lost.t == pytest.approx(10.0 + 5.0 * math.log(3.5e6 / P.clamp_hold_pressure_pa), abs=0.015)
    assert next(r for r in recs if r.warning).t <= report.t


# --- 2. every scan of Y1 counts; a lowering credits only supplied YN1 time ----------------------------------
def _double_home_fault(cycles: str) -> str:
    return ("duration: 40\nevents:\n  - {t: 0.0, fault: a1_stuck_closed, active: true}\n"
            "  - {t: 0.0, fault: x1_frozen, active: true}\n  - {t: 0.5, cmd: clamp}\n" + cycles)


def test_a_raise_cut_short_by_a_power_loss_counts() -> None:
    """The audit's case: with A1 stuck closed and X1 frozen at home, raises of one scan each cut short by a power
    loss left the count at 0, and a release was accepted 12.7 mm up. Each scan of Y1 now counts when it is
    driven."""
    cycles = ""
    for k in range(26):
        t = 3.0 + k * 1.0
        cycles += (f"  - {{t: {t:.2f}, cmd: raise}}\n  - {{t: {t + 0.01:.2f}, fault: power_loss, active: true}}\n"
                   f"  - {{t: {t + 0.2:.2f}, fault: power_loss, active: false}}\n  - {{t: {t + 0.3:.2f}, cmd: reset}}\n"
                   f"  - {{t: {t + 0.4:.2f}, cmd: clamp}}\n")
    recs = records(_double_home_fault(cycles + "  - {t: 30.0, cmd: release}\n"))
    up = at(recs, 29.9)
    # 26 scans of raising, 13.2 mm, less the creep over the 27 s (1e-6 m/s)
    assert up.position_m == pytest.approx(26 * P.main.extend_speed_m_s * P.scan_dt_s, abs=30 * P.check_valve_drift_m_s)
    assert up.position_m > P.release_safe_height_m and up.a1 and up.x1_m == 0.0  # both home channels read home
    refusal = at(recs, 30.0).refused
    assert refusal == "release refused: Y1 ran 0.26 s with no measured motion on X1 since the last lowering; lower first"
    assert all(r.clamp_travel == 1.0 for r in recs if r.t > 2.5)


def test_a_lowering_without_supply_undoes_nothing() -> None:
    """The audit's case: a lowering with the supply lost (YN1 and the pump on, no flow) was credited, and the
    release accepted 22.9 mm up. Now the lost supply cancels it (B1 reads no delivery), and no scan without
    delivery is credited."""
    recs = records(_double_home_fault("  - {t: 3.0, cmd: raise}\n  - {t: 3.45, cmd: stop}\n"
                                      "  - {t: 4.0, fault: supply_pressure_loss, active: true}\n"
                                      "  - {t: 4.5, cmd: lower}\n  - {t: 6.0, cmd: stop}\n"
                                      "  - {t: 7.0, fault: supply_pressure_loss, active: false}\n"
                                      "  - {t: 7.5, cmd: reset}\n  - {t: 8.0, cmd: clamp}\n"
                                      "  - {t: 9.0, cmd: release}\n"))
    assert at(recs, 8.9).position_m > 0.02
    assert at(recs, 9.0).refused.startswith("release refused: Y1 ran 0.45 s with no measured motion on X1")
    assert all(r.clamp_travel == 1.0 for r in recs if r.t > 2.5)


def test_the_lowering_credit_counts_only_scans_with_the_pump_delivering() -> None:
    """On the interlock: a lowering at home after 0.4 s of unmeasured raise; without delivery (B1 open) nothing
    is credited; with it, once its YN1 time past the line lag covers 0.4 s at the speed ratio, the count goes."""
    cfg = InterlockConfig.from_params(P)
    dt = 10_000_000
    state = InterlockState(mode=Mode.LOWERING, clamp_request=True, p2_made=True, confirm_ns=cfg.confirm_delay_ns,
                           unmeasured_ns=400_000_000, hold_armed=True)
    dry, _ = interlock.step(state, Inputs(command=Command.LOWER, b2=True, p2_pa=3.5e6, a1=True, x1_m=0.0, b1=False),
                            dt, cfg)
    assert dry.mode is Mode.FAULT and dry.fault_monitor is interlock.Monitor.SUPPLY_LOST
    assert dry.unmeasured_ns == 400_000_000  # the scan without delivery credited nothing
    s = state
    for k in range(1, 60):
        s, _ = interlock.step(s, Inputs(command=Command.LOWER, b2=True, p2_pa=3.5e6, a1=True, x1_m=0.0, b1=True),
                              dt, cfg)
        if s.unmeasured_ns == 0:
            break
    # undone once (k dt - L) 4/3 >= 0.4 s: k dt >= 0.3 s + 0.027 s
    assert k * dt / 1e9 == pytest.approx(0.3 + P.lower_lag_s, abs=0.011)


# --- 3. the stall monitor cannot be blinded by drift ------------------------------------------------------
def test_drift_cannot_look_like_motion_to_the_stall_monitor() -> None:
    """The audit's 1e-5 m of stall travel against 1e-4 m/s of drift is refused (tests/lift_hydraulics/test_lift_params.py);
    at the least travel the cross-check accepts, a lowering whose only motion is the creep stalls in time."""
    from youbot_core.declared_params import from_mapping
    from youbot_core.errors import ConfigError

    with pytest.raises(ConfigError, match="stall_min_travel_m must be more than 2 x that"):
        from_mapping(LiftParams, {"stall_min_travel_m": 1e-5, "check_valve_drift_m_s": 1e-4})
    p = from_mapping(LiftParams, {"stall_min_travel_m": 1.01e-4, "check_valve_drift_m_s": 1e-4})
    cfg = InterlockConfig.from_params(p)
    dt = 10_000_000
    s = InterlockState(mode=Mode.CLAMPED, clamp_request=True, p2_made=True, confirm_ns=cfg.confirm_delay_ns,
                       hold_armed=True)
    x1 = 0.2
    for k in range(200):
        s, _ = interlock.step(s, Inputs(command=Command.LOWER, b2=True, p2_pa=3.5e6, a1=False, x1_m=x1, b1=True),
                              dt, cfg)
        x1 -= p.check_valve_drift_m_s * dt / 1e9  # creep only: the lowering moves nothing else
        if s.mode is Mode.FAULT:
            break
    assert s.fault_monitor is interlock.Monitor.STALL and k * dt / 1e9 == pytest.approx(p.stall_time_s, abs=0.011)


# --- 4. no unexpected start-up when the supply returns ----------------------------------------------------
def test_the_clamp_stroke_does_not_resume_when_the_supply_returns() -> None:
    """The audit's case: supply lost mid clamp-stroke, then back: the stroke went on with no new command."""
    recs = records("duration: 8\nevents:\n  - {t: 0.5, cmd: clamp}\n"
                   "  - {t: 1.0, fault: supply_pressure_loss, active: true}\n"
                   "  - {t: 1.5, fault: supply_pressure_loss, active: false}\n"
                   "  - {t: 3.0, cmd: reset}\n  - {t: 4.0, cmd: clamp}\n")
    stopped = at(recs, 1.01).clamp_travel
    assert 0.2 < stopped < 0.5
    assert all(r.clamp_travel == stopped and not (r.y2 or r.pump) for r in recs if 1.01 <= r.t < 4.0)
    lost = next(r for r in recs if r.fault)
    assert lost.t == pytest.approx(1.01) and lost.monitor == "supply_lost"
    assert at(recs, 4.5).clamp_travel > stopped  # the new command, and only it, moves them
    assert recs[-1].state == "CLAMPED"


def test_a_raise_does_not_resume_when_the_supply_returns_within_the_stall_time() -> None:
    """Supply lost for 0.3 s (under the 0.5 s stall time) while raising: before, the raise went on when it came
    back; now nothing moves until a reset and a new command."""
    recs = records(f"duration: 10\nevents:\n{RAISE_TO_03[:-len('  - {t: 9.0, cmd: stop}') - 1]}"
                   "  - {t: 4.0, fault: supply_pressure_loss, active: true}\n"
                   "  - {t: 4.3, fault: supply_pressure_loss, active: false}\n")
    here = at(recs, 4.0).position_m
    assert all(r.position_m <= here + 1e-9 and not (r.y1 or r.pump) for r in recs if r.t >= 4.01)
