"""The safety invariants (lift_hydraulics.invariants) are independent of the plant and the interlock, and each rule
fires: real traces of the shipped scenarios are recorded scan by scan, then doctored one fact at a time (issue 27,
item 6). A rule that could not fire on a doctored trace would be a check that cannot fail.
"""

from __future__ import annotations

import ast
import functools
from dataclasses import replace
from pathlib import Path

import pytest

import lift_hydraulics
from lift_hydraulics import invariants, scenario
from lift_hydraulics.coils import Coils
from lift_hydraulics.emulator import coils_of
from lift_hydraulics.interlock import Command
from lift_hydraulics.invariants import Limits, Operator, Physics, Watch, check
from lift_hydraulics.lift_faults import Fault
from lift_hydraulics.lift_params import LiftParams

SCENARIOS = Path(lift_hydraulics.__file__).parent / "scenarios"
P = LiftParams()
LIMITS = Limits.of(P, P.scan_dt_s)
Scan = tuple[Physics, Operator, bool]


@functools.lru_cache(maxsize=None)
def trace(name: str) -> tuple[Scan, ...]:
    """Every scan of a shipped scenario as the invariants see it: the physics, the operator's inputs, the report."""
    seen: list[Scan] = []

    def record(checker, before, after, rec, faults, *, estop, command):
        physics = invariants.physics_of_scan(before.plant, after.plant, coils_of(rec), faults, rec.b2, rec.a1,
                                             rec.x1_m, rec.p2_pa)
        seen.append((physics, Operator(estop=estop or command is Command.ESTOP, command=command), rec.fault is not None))

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(scenario, "check_scan", record)
        list(scenario.run(scenario.load_scenario(SCENARIOS / f"{name}.yaml")))
    return tuple(seen)


def judge(scans) -> tuple[int, str] | None:
    """The first (scan index, broken rule) of a trace, or None."""
    watch = Watch()
    for i, (physics, operator, reported) in enumerate(scans):
        watch, broken = check(physics, operator, reported, watch, LIMITS)
        if broken is not None:
            return i, broken
    return None


def doctored(scans, index: int, **changes) -> list[Scan]:
    """The trace with scan ``index``'s physics (or ``operator=`` / ``reported=``) changed."""
    out = list(scans)
    physics, operator, reported = out[index]
    operator = changes.pop("operator", operator)
    reported = changes.pop("reported", reported)
    out[index] = (replace(physics, **changes), operator, reported)
    return out


def first(scans, predicate) -> int:
    return next(i for i, s in enumerate(scans) if predicate(*s))


@pytest.mark.parametrize("name", ["normal_cycle", "estop", "power_loss", "supply_pressure_loss", "clamp_leak",
                                  "a1_stuck_closed_x1_frozen", "b2_stuck_closed_at_contact", "y2_coil_open"])
def test_the_real_traces_keep_every_rule(name: str) -> None:
    assert judge(trace(name)) is None


def test_rule_1_clamped_motion_fires() -> None:
    scans = trace("normal_cycle")
    i = first(scans, lambda p, o, r: p.position_after_m > p.position_before_m + 1e-6)  # raising
    broken = judge(doctored(scans, i, clamp_before_pa=0.9 * P.clamp_hold_pressure_pa))
    assert broken == (i, "1 clamped motion: the main cylinder moved while the clamps did not hold")


def test_rule_2_release_at_home_fires() -> None:
    scans = trace("normal_cycle")
    i = first(scans, lambda p, o, r: p.position_before_m > 0.1 and not (p.coils.y1 or p.coils.yn1))  # held up
    broken = judge(doctored(scans, i, travel_after=0.99))
    assert broken is not None and broken[0] == i and broken[1].startswith("2 release at home: the clamps opened")


def test_rule_3_exclusive_valves_fires() -> None:
    scans = trace("normal_cycle")
    i = first(scans, lambda p, o, r: p.coils.y1)
    assert judge(doctored(scans, i, coils=Coils(y1=True, yn1=True, y2=True, pump=True))) == (
        i, "3 exclusive valves: Y1 with YN1, or Y2 with YN2")


def test_rule_4_judges_the_estop_input_not_the_logics_flag() -> None:
    """The E-stop input alone decides: a trace in which the operator pressed it and the PLC went on raising (as the
    runner did with ``cmd: [estop, raise]``) breaks rule 4, whatever the PLC made of the input."""
    scans = trace("normal_cycle")
    i = first(scans, lambda p, o, r: p.coils.y1)
    pressed = doctored(scans, i, operator=Operator(estop=True, command=Command.RAISE))
    assert judge(pressed) == (i, "4 E-stop: a coil, the pump, the clamps or the load moved after an E-stop input")
    # after the reset, until a new command
    scans = trace("estop")
    reset = first(scans, lambda p, o, r: o.command is Command.RESET and not o.estop and p.faults == frozenset()
                  and not any(s[1].estop for s in scans[scans.index((p, o, r)):]))
    assert judge(doctored(scans, reset + 1, coils=Coils(y2=True, pump=True))) == (
        reset + 1, "4 E-stop: a coil, the pump, the clamps or the load moved after an E-stop input, before a new "
                   "command")


def test_rule_5_power_return_fires() -> None:
    scans = trace("power_loss")
    back = first(scans, lambda p, o, r: p.powered and any(not s[0].powered for s in scans[:scans.index((p, o, r))]))
    assert judge(doctored(scans, back, coils=Coils(pump=True))) == (
        back, "5 power return: a coil, the pump, the clamps or the load moved after a loss of control power")


def test_rule_6_no_descent_without_yn1_fires() -> None:
    scans = trace("normal_cycle")
    i = first(scans, lambda p, o, r: p.position_before_m > 0.1 and not p.coils.y1)
    physics = scans[i][0]
    assert judge(doctored(scans, i, position_after_m=physics.position_before_m - 0.001)) == (
        i, "6 no descent without YN1: the load went down with YN1 closed")


def test_rule_7_hold_at_height_fires_unless_reported_in_time() -> None:
    scans = trace("normal_cycle")
    i = first(scans, lambda p, o, r: p.position_after_m > 0.1 and not (p.coils.y1 or p.coils.yn1))  # held up
    broken = judge(doctored(scans, i, clamp_after_pa=0.9 * P.clamp_hold_pressure_pa))
    assert broken is not None and broken[0] == i
    assert broken[1] == ("7 hold at height: the clamps stopped holding the load "
                         f"{scans[i][0].position_after_m:.4f} m up (2.195 MPa) and no fault was reported")
    # the shipped clamp leak loses the hold at height after the report: take the report away, and it fires
    leak = trace("clamp_leak")
    lost = first(leak, lambda p, o, r: p.position_after_m > P.release_safe_height_m
                 and not LIMITS.holding(p.travel_after, p.clamp_after_pa))
    unreported = [(p, o, False) for p, o, _ in leak]
    # 7, or 9 first: the leak's detection (FAULT_HOLD keeps Y2 feeding, so the fed leak's demand stands on)
    assert judge(unreported)[1].startswith(("7 hold at height", "9 detection: clamp_leak not reported"))
    assert judge(leak) is None and lost > 0


def test_rule_8_supply_return_fires() -> None:
    scans = trace("supply_pressure_loss")
    back = first(scans, lambda p, o, r: p.supply and any(not s[0].supply for s in scans[:scans.index((p, o, r))]))
    assert judge(doctored(scans, back + 5, coils=Coils(y2=True, pump=True))) == (
        back + 5, "8 supply return: a coil, the pump, the clamps or the load moved after the supply returned, before "
                  "a new command")


def test_rule_9_detection_bound_fires() -> None:
    """b2_stuck_closed at contact is found when the release vents the clamps: 0.2 s (the discrepancy time) after
    B2 made and P2 low disagree; withhold that report and the bound, 0.22 s, passes."""
    scans = trace("b2_stuck_closed_at_contact")
    unreported = [(p, o, False) for p, o, _ in scans]
    broken = judge(unreported)
    assert broken is not None and broken[1] == ("9 detection: b2_stuck_closed not reported within 0.22 s of its demand "
                                                "(B2 made with P2 below its reset point, or open with P2 above its set "
                                                "point)")


def test_the_invariants_import_none_of_the_plants_or_the_logics_helpers() -> None:
    """Independent of what they judge: no import of the plant (hydraulics), the emulator, the exploration; of the
    interlock only the Command names; no clamps_hold, releasing, acting."""
    tree = ast.parse((Path(invariants.__file__)).read_text(encoding="utf-8"))
    imported = {(node.module, alias.name) for node in ast.walk(tree) if isinstance(node, ast.ImportFrom)
                for alias in node.names}
    modules = {m for m, _ in imported}
    assert not modules & {"lift_hydraulics.hydraulics", "lift_hydraulics.emulator", "lift_hydraulics.verification",
                          "lift_hydraulics.scenario"}, modules
    assert {name for m, name in imported if m == "lift_hydraulics.interlock"} == {"Command"}
    names = {node.id for node in ast.walk(tree) if isinstance(node, ast.Name)} | \
        {node.attr for node in ast.walk(tree) if isinstance(node, ast.Attribute)}
    assert not names & {"clamps_hold", "releasing", "acting", "flow_available", "clamp_hold_pressure_pa"}


def test_the_clamp_force_is_worked_out_here() -> None:
    """mu p A n >= m g with the declared geometry: 250 kg needs 2.4387 MPa on four 20 mm clamps at mu = 0.8."""
    need = 250.0 * 9.80665 / (0.8 * 3.141592653589793 * 0.02 ** 2 / 4 * 4)
    assert LIMITS.holding(1.0, need * (1 + 1e-9)) and not LIMITS.holding(1.0, need * (1 - 1e-9))
    assert not LIMITS.holding(0.999, 3.5e6)  # not in contact: no force on the workpiece
    assert need == pytest.approx(P.clamp_hold_pressure_pa)  # the same as the plant's, from its own formula


def test_a_fault_detected_once_stays_detected_until_it_clears() -> None:
    """After a report, a latched channel error is acknowledged by the reset: the fault is not reported again while
    it lasts, and rule 9 does not ask it to be."""
    physics = Physics(position_before_m=0.0, position_after_m=0.0, travel_before=1.0, travel_after=1.0,
                      clamp_before_pa=3.5e6, clamp_after_pa=3.5e6, coils=Coils(), faults=frozenset({Fault.B2_STUCK_OPEN}),
                      b2=False, a1=True, x1_m=0.0, p2_pa=3.5e6)
    idle = Operator(estop=False, command=Command.NONE)
    watch, broken = check(physics, idle, True, Watch(), LIMITS)
    assert broken is None and watch.detected == {Fault.B2_STUCK_OPEN}
    for _ in range(100):
        watch, broken = check(physics, idle, False, watch, LIMITS)
        assert broken is None
    cleared = replace(physics, faults=frozenset())
    watch, _ = check(cleared, idle, False, watch, LIMITS)
    assert watch.detected == frozenset()
