"""The fault reaction that keeps the hold (issue 27, attack findings 5 and 6).

A clamp-pressure fault found with the load off home while Y2 feeds the clamps latches FAULT_HOLD: Y2 and the pump
keep feeding (a leak the pump makes up for still holds the load), and the only way on is lowering home
(FAULT_LOWERING, hold-to-run), which settles in the ordinary FAULT (pump off, valves centred) once A1 and X1 agree on
home. A reset is refused while the hold it lost is still lost with the load off home. Every scenario here is judged
on the plant's physical fields (position, clamp travel and pressure against m g / (mu A n), the coils as driven),
never on what the logic believes; the expectations are derived here from the parameters.
"""

from __future__ import annotations

import math
from dataclasses import replace

import pytest

from lift_hydraulics import interlock
from lift_hydraulics.coils import Coils
from lift_hydraulics.interlock import (AUTOMATIC, COILS, HOLD_KEEPING, MONITORS, TRANSITIONS, Event, Guard, Mode,
                                       Monitor, Rule, TransitionTableError, validate_table)
from lift_hydraulics.lift_params import LiftParams
from lift_hydraulics.scenario import parse_scenario, run

G = 9.80665
P = LiftParams()
#: The largest leak ratio the cross-checks accept: the fed pressure plus P2's tolerance below the fed monitor's point.
RATIO_TOP = (P.clamp_feed_min_pa - P.p2_tolerance_pa) / P.clamp_supply_pressure_pa
#: Below this the fed clamps do not hold the load at all (the pump cannot make up for the leak).
RATIO_HOLDS = P.clamp_hold_pressure_pa / P.clamp_supply_pressure_pa


def need_pa(p: LiftParams) -> float:
    """The clamp pressure the load needs, m g / (mu A n), Pa: derived here, not taken from the package."""
    return p.load_kg * G / (p.clamp_friction * math.pi * p.clamp_bore_m ** 2 / 4.0 * p.clamp_count)


def held(r, p: LiftParams) -> bool:
    return r.clamp_travel >= 1.0 and r.clamp_pressure_pa >= need_pa(p)


def records(text: str) -> tuple[LiftParams, list]:
    scenario = parse_scenario(text, source="hold-fault")
    return scenario.params, list(run(scenario, check=True))  # the invariants, every scan, too


def test_the_ratio_ends_are_the_declared_ones() -> None:
    assert 0.9285 < RATIO_TOP < 0.9286  # (3.35 - 0.1) / 3.5
    LiftParams(clamp_leak_pressure_ratio=RATIO_TOP - 1e-6)
    with pytest.raises(ValueError, match="clamp_leak_pressure_ratio"):
        LiftParams(clamp_leak_pressure_ratio=RATIO_TOP + 1e-4)
    assert abs(need_pa(P) - P.clamp_hold_pressure_pa) < 1.0
    assert round(RATIO_HOLDS, 3) == 0.697  # the README's figures
    assert round((need_pa(P) + P.p2_tolerance_pa) / P.clamp_supply_pressure_pa, 4) == 0.7253
    # the lowering out of FAULT_HOLD: P2 at the hold fault point plus its tolerance, B2 made (its reset and set points)
    assert round((P.clamp_hold_fault_pa + P.p2_tolerance_pa) / P.clamp_supply_pressure_pa, 3) == 0.795
    assert round(P.b2_reset_pa / P.clamp_supply_pressure_pa, 3) == 0.8
    assert round(P.b2_set_pa / P.clamp_supply_pressure_pa, 3) == 0.914


def test_the_clamp_watchdogs_bound_at_the_slow_end_of_the_clamp_flow_is_32_s() -> None:
    """The lift README's residual risk: clamp_flow_m3_s is declared from 4e-6 m^3/s, where y2_coil_open's bound
    (the clamp watchdog in whole scans plus 2) is 32 s."""
    from youbot_core.declared_params import from_mapping, to_mapping
    from youbot_core.errors import ConfigError

    from lift_hydraulics.detection import DEMANDS
    from lift_hydraulics.lift_faults import Fault

    with pytest.raises(ConfigError, match="'clamp_flow_m3_s' = 3.9e-06 is out of range: must be >= 4e-06"):
        from_mapping(LiftParams, {**to_mapping(P), "clamp_flow_m3_s": 3.9e-6})
    slow = LiftParams(clamp_flow_m3_s=4e-6)
    assert round(max(b.bound_s(slow, slow.scan_dt_s) for b in DEMANDS[Fault.Y2_COIL_OPEN])) == 32


#: (height, the raise's stop command or none (the top), leak onset, lower command, reset refused at, reset at) s
AT_01 = (0.102, "  - {t: 5.0, cmd: stop}\n", 5.0, 11.0, 9.0, 17.0)
AT_TOP = (P.stroke_m - P.top_band_m, "", 14.0, 20.0, 19.0, 33.0)


@pytest.mark.parametrize("where", [AT_01, AT_TOP], ids=["0.1m", "top"])
@pytest.mark.parametrize("ratio", [0.8, 0.9, RATIO_TOP - 1e-6])
def test_a_leak_found_while_fed_keeps_the_hold_and_lowers_home(ratio: float, where: tuple) -> None:
    """From a ratio whose fed pressure both clamp channels show holds the load (B2 made: at least its reset point,
    0.8 of the supply) to the top of the declared range, at 0.1 m and at the top of the stroke: the fed monitor finds
    the leak, the clamps stay fed
    (force at or above the weight every scan with the load up), a reset is refused while the load is up, the lowering
    brings it home with the clamps holding, and there the lift settles with the pump off and every valve centred;
    the reset is then accepted."""
    height, stop, leak_t, lower_t, refused_t, reset_t = where
    duration = reset_t + 1.0
    p, recs = records(f"duration: {duration}\nparams: {{clamp_leak_pressure_ratio: {ratio}}}\nevents:\n"
                      f"  - {{t: 0.5, cmd: clamp}}\n  - {{t: 3.0, cmd: raise}}\n{stop}"
                      f"  - {{t: {leak_t}, fault: clamp_leak, active: true}}\n  - {{t: {refused_t}, cmd: reset}}\n"
                      f"  - {{t: {lower_t}, cmd: lower}}\n  - {{t: {reset_t}, cmd: reset}}\n")
    assert ratio * p.clamp_supply_pressure_pa >= need_pa(p) + p.p2_tolerance_pa
    at_leak = next(r for r in recs if r.t >= leak_t - 1e-9)
    assert at_leak.position_m >= height - 0.002
    unheld = [(round(r.t, 2), round(r.position_m, 3), round(r.clamp_pressure_pa / 1e6, 3)) for r in recs
              if r.position_m > p.release_safe_height_m and not held(r, p)]
    assert unheld == [], f"the hold lost with the load up: {unheld[:3]}"
    after = [r for r in recs if r.t >= leak_t - 1e-9]
    assert not any(r.y1 or r.yn2 for r in after), "a raise or a release after the leak"
    before_lower = [r for r in after if r.t < lower_t - 1e-9]
    assert before_lower[-1].y2 and before_lower[-1].pump and not before_lower[-1].yn1  # fed, not moving
    assert abs(before_lower[-1].position_m - at_leak.position_m) < 1e-3
    refused = next(r for r in recs if r.t >= refused_t - 1e-9)
    assert refused.refused and refused.refused.startswith("reset refused"), refused.refused
    home = next(r for r in recs if r.t >= lower_t and r.position_m <= p.a1_made_below_m and not r.yn1)
    assert home.t - lower_t <= at_leak.position_m / p.main.retract_speed_m_s + 0.5
    settled = [r for r in recs if home.t + 0.05 <= r.t < reset_t - 1e-9]
    assert settled and all(not (r.y1 or r.yn1 or r.y2 or r.yn2 or r.pump) for r in settled)
    assert all(r.position_m <= p.release_safe_height_m for r in settled)
    end = recs[-1]
    assert end.state == "HELD" and end.fault is None  # at home the reset is accepted


def test_a_leak_that_only_p2_shows_holding_stays_up_fed() -> None:
    """Between the need plus P2's tolerance (0.7253 of the supply) and B2's reset point (0.8): fed, the clamps hold
    the load, but B2 opens, so only P2 says so. The lowering out of FAULT_HOLD needs both channels (a P2 frozen in
    that band would lower a load the clamps no longer hold): a lowering under way stops in the scan B2 opens
    (2.555 + 0.945 exp(-t / 5 s) MPa reaches 2.8 MPa 6.75 s into the leak), a later one is refused with that reason,
    and the load stays up, the clamps fed and holding, the pump running, until the leak is repaired."""
    ratio = 0.73
    p, recs = records(f"duration: 20\nparams: {{clamp_leak_pressure_ratio: {ratio}}}\nevents:\n"
                      "  - {t: 0.5, cmd: clamp}\n  - {t: 3.0, cmd: raise}\n  - {t: 6.0, cmd: stop}\n"
                      "  - {t: 6.0, fault: clamp_leak, active: true}\n  - {t: 12.0, cmd: lower}\n"
                      "  - {t: 13.5, cmd: stop}\n  - {t: 15.0, cmd: lower}\n")
    assert need_pa(p) + p.p2_tolerance_pa <= ratio * p.clamp_supply_pressure_pa < p.b2_reset_pa
    after = [r for r in recs if r.t >= 6.0 - 1e-9]
    assert all(held(r, p) for r in after) and not any(r.y1 or r.yn2 for r in after)
    opened = next(r for r in after if not r.b2)
    assert opened.t == pytest.approx(6.0 + 5.0 * math.log(0.945 / 0.245), abs=0.015)
    assert min(recs, key=lambda r: abs(r.t - 12.5)).state == "FAULT_LOWERING"  # B2 still made: both channels show the hold
    assert opened.state == "FAULT_HOLD" and not opened.yn1 and opened.position_m > p.release_safe_height_m
    lower = min(recs, key=lambda r: abs(r.t - 15.0))
    assert lower.state == "FAULT_HOLD" and lower.refused.startswith("lower refused: P2 reads 2.7")
    assert "B2 open" in lower.refused, lower.refused
    assert not any(r.yn1 for r in recs if r.t >= opened.t - 1e-9)
    assert recs[-1].state == "FAULT_HOLD" and recs[-1].y2 and recs[-1].pump and held(recs[-1], p)


def test_at_a_ratio_whose_fed_pressure_does_not_hold_nothing_moves_unheld() -> None:
    """At the low end of the declared range (a leak the pump cannot make up for: fed, 1.7 kPa) the hold is lost
    whatever the PLC does. The fault is reported before the hold is gone, the lowering is refused (P2 does not show
    a hold: moving an unheld load would drop it), and the main cylinder does not move while the clamps do not hold."""
    p, recs = records("duration: 14\nparams: {clamp_leak_pressure_ratio: 0.0005}\nevents:\n"
                      "  - {t: 0.5, cmd: clamp}\n  - {t: 3.0, cmd: raise}\n  - {t: 5.0, cmd: stop}\n"
                      "  - {t: 5.0, fault: clamp_leak, active: true}\n  - {t: 10.0, cmd: lower}\n")
    unheld = [r for r in recs if r.position_m > p.release_safe_height_m and not held(r, p)]
    assert unheld, "the leak no longer empties the fed clamps"
    assert unheld[0].fault is not None  # reported by then
    assert recs[-1].position_m >= unheld[0].position_m - p.check_valve_drift_m_s * 10.0 - 1e-9
    lower = next(r for r in recs if r.t >= 10.0 - 1e-9)
    assert lower.refused and "do not surely hold" in lower.refused
    assert not any(r.yn1 or r.y1 for r in recs if r.t >= 5.0)


def test_the_estop_still_wins_and_a_fed_leak_then_loses_the_hold() -> None:
    """The E-stop de-energises everything, FAULT_HOLD included (ISO 13850, ISO 4413: no actuator energised). With a
    leak the pump made up for, the locked clamps then empty with the load up: a residual risk of the E-stop's
    category, measured here (the README states it). Ratio 0.9 at 0.102 m, leak at 5 s, E-stop at 11 s: the hold is
    lost tau ln(p0 / need) after the E-stop, p0 the clamp pressure then; it is reported before (the hold margin)."""
    p, recs = records("duration: 15\nparams: {clamp_leak_pressure_ratio: 0.9}\nevents:\n"
                      "  - {t: 0.5, cmd: clamp}\n  - {t: 3.0, cmd: raise}\n  - {t: 5.0, cmd: stop}\n"
                      "  - {t: 5.0, fault: clamp_leak, active: true}\n  - {t: 11.0, cmd: estop}\n")
    before = [r for r in recs if r.t < 11.0 - 1e-9][-1]
    assert before.state == "FAULT_HOLD" and before.y2 and before.pump
    after = [r for r in recs if r.t >= 11.0 - 1e-9]
    assert all(not (r.y1 or r.yn1 or r.y2 or r.yn2 or r.pump) for r in after) and after[0].state == "ESTOP"
    lost = next(r for r in after if not held(r, p))
    expected = p.clamp_leak_tau_s * math.log(before.clamp_pressure_pa / need_pa(p))
    assert abs((lost.t - 11.0) - expected) <= p.scan_dt_s + 1e-9
    assert round(before.clamp_pressure_pa / 1e6, 2) == 3.26 and round(lost.t - 11.0, 2) == 1.45  # the README's figures
    assert lost.position_m > p.release_safe_height_m and lost.fault is not None


def test_a_reset_is_refused_while_the_hold_is_lost_up_and_accepted_once_it_is_not() -> None:
    """E-stop at 0.102 m, a seal leak (ratio 0.92: fed above B2's set point) after it: the reset acknowledges the
    E-stop but not the fault, with the cause named, while the load is up and P2 below the hold fault point; a second
    reset is refused likewise; nothing is driven until a new clamp command feeds the clamps again (the hold comes
    back, B2 makes again), from which only a lowering home is possible; at home the reset is accepted."""
    p, recs = records("duration: 22\nparams: {clamp_leak_pressure_ratio: 0.92}\nevents:\n"
                      "  - {t: 0.5, cmd: clamp}\n  - {t: 3.0, cmd: raise}\n"
                      "  - {t: 5.0, cmd: stop}\n  - {t: 5.5, estop: true}\n  - {t: 6.0, fault: clamp_leak, active: true}\n"
                      "  - {t: 6.5, estop: false}\n  - {t: 9.0, cmd: reset}\n  - {t: 11.0, cmd: reset}\n"
                      "  - {t: 12.0, cmd: clamp}\n  - {t: 13.0, cmd: raise}\n  - {t: 16.0, cmd: lower}\n"
                      "  - {t: 21.0, cmd: reset}\n")
    for t in (9.0, 11.0):
        r = next(r for r in recs if r.t >= t - 1e-9)
        assert r.state == "FAULT" and r.refused and "the clamp hold is lost with the load off home" in r.refused
        assert r.position_m > p.release_safe_height_m and not held(r, p) and r.fault is not None
    assert all(r.fault is not None for r in recs if r.position_m > p.release_safe_height_m and not held(r, p))
    assert not any(r.y1 or r.yn1 or r.y2 or r.yn2 or r.pump for r in recs if 5.5 <= r.t < 12.0 - 1e-9)
    refed = [r for r in recs if 12.0 - 1e-9 <= r.t < 16.0 - 1e-9]
    assert all(r.y2 and r.pump and not (r.y1 or r.yn1 or r.yn2) for r in refed)
    assert held(refed[-1], p) and abs(refed[-1].position_m - refed[0].position_m) < 1e-3  # the raise refused
    home = next(r for r in recs if r.t >= 16.0 and r.position_m <= p.a1_made_below_m and not r.yn1)
    assert all(held(r, p) for r in recs if 16.0 <= r.t <= home.t)
    assert recs[-1].state == "HELD" and recs[-1].fault is None


def test_in_fault_hold_raise_release_and_reset_are_refused() -> None:
    p, recs = records("duration: 12\nparams: {clamp_leak_pressure_ratio: 0.9}\nevents:\n"
                      "  - {t: 0.5, cmd: clamp}\n  - {t: 3.0, cmd: raise}\n  - {t: 5.0, cmd: stop}\n"
                      "  - {t: 5.0, fault: clamp_leak, active: true}\n  - {t: 9.0, cmd: raise}\n"
                      "  - {t: 9.5, cmd: release}\n  - {t: 10.0, cmd: reset}\n  - {t: 10.5, cmd: stop}\n")
    for t in (9.0, 9.5, 10.0):
        r = next(r for r in recs if r.t >= t - 1e-9)
        assert r.state == "FAULT_HOLD" and r.refused and "only lowering home" in r.refused, r.refused
    assert all(r.y2 and r.pump and not (r.y1 or r.yn1 or r.yn2) for r in recs if r.t >= 9.0)
    assert all(held(r, p) for r in recs if r.position_m > p.release_safe_height_m)


# --- the table's checks state the rules: a doctored table is refused at import -------------------------------------

def _tables(**change) -> dict:
    tables = {"table": dict(TRANSITIONS), "coils": dict(COILS), "monitors": dict(MONITORS),
              "automatic": dict(AUTOMATIC), "holding": dict(HOLD_KEEPING)}
    for name, edit in change.items():
        edit(tables[name])
    return tables


def _without_key(key):
    return lambda d: d.pop(key)


def _set(key, value):
    return lambda d: d.__setitem__(key, value)


DOCTORED = {
    "the feed fault stops the pump at height": (
        {"holding": _set(Monitor.CLAMP_FEED, frozenset({Mode.CLAMPED, Mode.LOWERING}))}, "must keep the feed"),
    "a fault that keeps the hold from a mode that has no hold_fault row": (
        {"table": _without_key((Mode.RAISING, Event.HOLD_FAULT))}, "hold_fault row to FAULT_HOLD"),
    "FAULT_HOLD stops feeding": ({"coils": _set(Mode.FAULT_HOLD, Coils())}, "keeps Y2 and the pump"),
    "FAULT_HOLD releases": ({"coils": _set(Mode.FAULT_HOLD, Coils(yn2=True, pump=True))}, "YN2 outside RELEASING"),
    "FAULT_HOLD raises": (
        {"table": _set((Mode.FAULT_HOLD, Event.RAISE), Rule(Mode.RAISING, (Guard.CLAMPS_CONFIRMED, Guard.NOT_TOP,
                                                                         Guard.RAISE_MEASURED)))},
        "motion may start only from CLAMPED"),
    "FAULT_HOLD reset": (
        {"table": _set((Mode.FAULT_HOLD, Event.RESET_HELD), Rule(Mode.HELD, (Guard.ESTOP_RELEASED, Guard.HOLD_KEPT)))},
        "FAULT_HOLD is left only by its lowering home"),
    "FAULT_HOLD to HELD on a stop": ({"table": _set((Mode.FAULT_HOLD, Event.STOP), Rule(Mode.HELD))},
                                     "FAULT_HOLD is left only"),
    "a reset without the hold kept": (
        {"table": _set((Mode.ESTOP, Event.RESET_HELD), Rule(Mode.HELD, (Guard.ESTOP_RELEASED,)))}, "the hold kept"),
    "the lowering out of FAULT_HOLD without the fed hold": (
        {"table": _set((Mode.FAULT_HOLD, Event.LOWER), Rule(Mode.FAULT_LOWERING, (Guard.NOT_HOME,)))},
        "motion needs the guards fed_hold"),
    "the lowering out of FAULT_HOLD ends home in CLAMPED": (
        {"table": _set((Mode.FAULT_LOWERING, Event.AT_HOME), Rule(Mode.CLAMPED))}, "ends only in a fault or a stop"),
    "a stall in the fault lowering stops the pump": (
        {"holding": _set(Monitor.STALL, frozenset())}, "must go back to FAULT_HOLD"),
    "a hold fault row into FAULT": (
        {"table": _set((Mode.CLAMPED, Event.HOLD_FAULT), Rule(Mode.FAULT))}, "leads only to FAULT_HOLD"),
    "a hold fault from HELD (it would start the pump)": (
        {"table": _set((Mode.HELD, Event.HOLD_FAULT), Rule(Mode.FAULT_HOLD))}, "from a mode that feeds"),
}


@pytest.mark.parametrize("name", sorted(DOCTORED))
def test_a_doctored_table_is_refused(name: str) -> None:
    change, message = DOCTORED[name]
    tables = _tables(**change)
    validate_table(TRANSITIONS, COILS, MONITORS, AUTOMATIC, HOLD_KEEPING)  # the shipped tables pass
    with pytest.raises(TransitionTableError, match=message):
        validate_table(tables["table"], tables["coils"], tables["monitors"], tables["automatic"], tables["holding"])


def test_the_step_keeps_the_feed_on_a_fed_leak_at_height_and_not_at_home() -> None:
    """The pure step: CLAMPED, fed, P2 low for the feed time: FAULT_HOLD off home (by X1 alone, or by A1 alone),
    FAULT at home (both channels)."""
    cfg = interlock.InterlockConfig.from_params(P)
    base = interlock.InterlockState(mode=Mode.CLAMPED, clamp_request=True, hold_armed=True, p2_made=True,
                                    confirm_ns=cfg.confirm_delay_ns, feed_low_ns=cfg.feed_time_ns)
    low = 0.5 * (cfg.feed_min_pa + cfg.b2_reset_pa)
    for a1, x1, mode in ((False, 0.1, Mode.FAULT_HOLD), (True, 0.1, Mode.FAULT_HOLD), (False, 0.0, Mode.FAULT_HOLD),
                         (True, 0.0, Mode.FAULT)):
        inputs = interlock.Inputs(b2=True, a1=a1, x1_m=x1, p2_pa=low, b1=True)
        state, out = interlock.step(replace(base), inputs, 10_000_000, cfg)
        assert state.mode is mode and state.fault_monitor is Monitor.CLAMP_FEED, (a1, x1, state.mode)
        assert out.coils == COILS[mode]
