"""Scenarios written to break the issue 27 design: faults combined, power and supply lost and back at the worst scan,
parameters at the ends of their ranges. Each runs through the product's invariants (every scan) and is judged again
here on the plant's physical fields by the test's own reading: the load never moves unclamped, the clamps never open
up, the hold is never lost up with nothing reported, nothing moves after a supply or power return or an E-stop
before a new command, and what each case is about (its check).
"""

from __future__ import annotations

import math

import pytest

from lift_hydraulics.lift_params import LiftParams
from lift_hydraulics.scenario import parse_scenario, run

G = 9.80665
RAISE_TO_02 = "  - {t: 0.5, cmd: clamp}\n  - {t: 3.0, cmd: raise}\n  - {t: 7.0, cmd: stop}\n"  # 4 s: 0.204 m


def force_n(r, p: LiftParams) -> float:
    return (p.clamp_friction * r.clamp_pressure_pa * math.pi * p.clamp_bore_m ** 2 / 4 * p.clamp_count
            if r.clamp_travel >= 1.0 else 0.0)


def judge(recs, p: LiftParams, events: list[tuple[float, str]]) -> list[str]:
    """What the test's reading of the physical fields finds wrong (empty: nothing)."""
    wrong = []
    reported = False
    drift = p.check_valve_drift_m_s * p.scan_dt_s + 1e-12
    quiet = False  # since a power loss, an E-stop or a supply or power return, no new command yet
    for a, b in zip(recs, recs[1:]):
        if a.fault is not None:
            reported = True
        elif a.state not in ("FAULT", "ESTOP", "POWER_OFF", "POWER_RESTORED"):
            reported = False  # a reset took the report away: a new loss needs a new one
        here = {kind for t, kind in events if abs(a.t - t) < 1e-9}
        if "command" in here:
            quiet = False
        if "power_loss" in a.faults or a.estop or "return" in here:
            quiet = True
        held = force_n(a, p) >= p.load_kg * G and force_n(b, p) >= p.load_kg * G
        moved = abs(b.position_m - a.position_m) > drift
        if moved and not held:
            wrong.append(f"{a.t:.2f}: moved unclamped")
        if b.clamp_travel < a.clamp_travel and a.position_m > p.release_safe_height_m:
            wrong.append(f"{a.t:.2f}: clamps opened {a.position_m:.4f} m up")
        if b.position_m > p.release_safe_height_m and force_n(b, p) < p.load_kg * G and not (reported or b.fault) \
                and "power_loss" not in b.faults:
            wrong.append(f"{b.t:.2f}: hold lost {b.position_m:.3f} m up, nothing reported")
        if quiet and (moved or b.clamp_travel != a.clamp_travel):
            wrong.append(f"{a.t:.2f}: moved after a stop or a return before a new command")
    return wrong


def _events(text: str) -> list[tuple[float, str]]:
    """(t, kind) of the file's returns (supply or power back: 'return') and new commands ('command')."""
    out = []
    for line in text.splitlines():
        line = line.strip()
        if not line.startswith("- {t:"):
            continue
        t = float(line.split("t:")[1].split(",")[0])
        if ("supply_pressure_loss" in line or "power_loss" in line) and "active: false" in line:
            out.append((t, "return"))
        if any(f"cmd: {c}" in line or f"cmd: [{c}" in line for c in ("clamp", "release", "raise", "lower")):
            out.append((t, "command"))
    return out


CASES: dict[str, tuple[str, object]] = {
    # 1. the fastest leak the range allows, near the largest ratio, on the coarsest scan: one scan before an E-stop
    "fast_leak_before_estop_coarse_scan": (
        "duration: 12\ndt: 0.1\nparams: {clamp_leak_pressure_ratio: 0.92, clamp_leak_tau_s: 1.0, "
        "clamp_hold_factor: 1.106}\nevents:\n" + RAISE_TO_02 +
        "  - {t: 8.9, fault: clamp_leak, active: true}\n  - {t: 9.0, estop: true}\n",
        lambda recs: next(r for r in recs if r.fault).monitor == "hold_margin"),
    # 2. the slowest leak: the fed pressure takes 90 s to show it; an E-stop at height comes first
    "slow_leak_estop_first": (
        "duration: 700\nparams: {clamp_leak_tau_s: 1000.0}\nevents:\n" + RAISE_TO_02 +
        "  - {t: 10.0, fault: clamp_leak, active: true}\n  - {t: 40.0, estop: true}\n",
        lambda recs: next(r for r in recs if r.fault).state == "ESTOP"),
    # 3. power lost one scan after a fast leak began at height: the hold goes while the PLC is off; it says so at
    #    the first powered scan
    "leak_then_power_loss_at_height": (
        "duration: 12\nparams: {clamp_leak_tau_s: 1.0}\nevents:\n" + RAISE_TO_02 +
        "  - {t: 8.0, fault: clamp_leak, active: true}\n  - {t: 8.01, fault: power_loss, active: true}\n"
        "  - {t: 10.0, fault: power_loss, active: false}\n",
        lambda recs: next(r for r in recs if r.t >= 10.0).fault is not None),
    # 4. supply lost at the very scan of a clamp from HELD at height (after an E-stop), then back
    "supply_lost_at_reclamp": (
        "duration: 14\nevents:\n" + RAISE_TO_02 + "  - {t: 8.0, estop: true}\n  - {t: 8.5, estop: false}\n"
        "  - {t: 9.0, cmd: reset}\n  - {t: 9.5, fault: supply_pressure_loss, active: true}\n"
        "  - {t: 9.5, cmd: clamp}\n  - {t: 10.0, fault: supply_pressure_loss, active: false}\n",
        lambda recs: next(r for r in recs if r.t > 9.5).monitor == "supply_lost"),
    # 5. supply lost while venting the release at home, and back: the release must not go on by itself
    "supply_lost_while_releasing": (
        "duration: 20\nevents:\n" + RAISE_TO_02 + "  - {t: 8.0, cmd: lower}\n  - {t: 12.0, cmd: release}\n"
        "  - {t: 12.02, fault: supply_pressure_loss, active: true}\n"
        "  - {t: 13.0, fault: supply_pressure_loss, active: false}\n",
        lambda recs: all(r.clamp_travel == next(x for x in recs if x.t > 12.03).clamp_travel
                         for r in recs if 12.03 < r.t < 20.0)),
    # 6. both home channels failed; a lowering with the supply lost undoes nothing, the release stays refused
    "double_home_fault_lowering_without_supply": (
        "duration: 14\nevents:\n  - {t: 0.0, fault: a1_stuck_closed, active: true}\n"
        "  - {t: 0.0, fault: x1_frozen, active: true}\n  - {t: 0.5, cmd: clamp}\n  - {t: 3.0, cmd: raise}\n"
        "  - {t: 3.4, cmd: stop}\n  - {t: 4.0, fault: supply_pressure_loss, active: true}\n"
        "  - {t: 4.0, cmd: lower}\n  - {t: 6.0, fault: supply_pressure_loss, active: false}\n"
        "  - {t: 7.0, cmd: reset}\n  - {t: 7.5, cmd: clamp}\n  - {t: 9.0, cmd: release}\n",
        lambda recs: next(r for r in recs if r.t >= 9.0).refused.startswith("release refused: Y1 ran 0.40 s")),
    # 7. power flickering every other scan through a raise, with both home channels failed: every scan counts
    "power_flicker_during_unmeasured_raise": (
        "duration: 12\nevents:\n  - {t: 0.0, fault: a1_stuck_closed, active: true}\n"
        "  - {t: 0.0, fault: x1_frozen, active: true}\n  - {t: 0.5, cmd: clamp}\n"
        + "".join(f"  - {{t: {3.0 + 0.6 * k:.2f}, cmd: raise}}\n  - {{t: {3.01 + 0.6 * k:.2f}, fault: power_loss, "
                  f"active: true}}\n  - {{t: {3.02 + 0.6 * k:.2f}, fault: power_loss, active: false}}\n"
                  f"  - {{t: {3.2 + 0.6 * k:.2f}, cmd: reset}}\n  - {{t: {3.3 + 0.6 * k:.2f}, cmd: clamp}}\n"
                  for k in range(12)) + "  - {t: 11.0, cmd: release}\n",
        lambda recs: next(r for r in recs if r.t >= 11.0).refused.startswith("release refused: Y1 ran 0.12 s")),
    # 8. raise and E-stop pressed together at height
    "estop_with_raise_in_one_list": (
        "duration: 10\nevents:\n  - {t: 0.5, cmd: clamp}\n  - {t: 3.0, cmd: raise}\n  - {t: 5.0, cmd: [raise, estop]}\n",
        lambda recs: all(r.state == "ESTOP" for r in recs if r.t >= 5.0)),
    # 9. reset and clamp together while the E-stop button is still pressed
    "reset_and_clamp_with_the_button_pressed": (
        "duration: 10\nevents:\n" + RAISE_TO_02 + "  - {t: 8.0, estop: true}\n  - {t: 9.0, cmd: [reset, clamp]}\n",
        lambda recs: all(r.state == "ESTOP" and not r.pump for r in recs if r.t >= 8.0)),
    # 10. a load within 1.5 % of the stall load on clamps that hold it: a slow but healthy start, no false stall
    "load_near_the_stall_load": (
        "duration: 20\nload_kg: 3085\nparams: {clamp_bore_m: 0.05, clamp_rod_m: 0.025, clamp_count: 8, "
        "clamp_flow_m3_s: 0.0005, overload_kg: 3160}\nevents:\n" + RAISE_TO_02 + "  - {t: 8.0, cmd: lower}\n"
        "  - {t: 14.0, cmd: release}\n",
        lambda recs: recs[-1].state == "UNCLAMPED" and not any(r.fault for r in recs)),
    # 11. the finest scan, a leak just inside the visible ratios at height
    "fine_scan_partial_leak": (
        "duration: 15\ndt: 0.001\nparams: {clamp_leak_pressure_ratio: 0.928}\nevents:\n" + RAISE_TO_02 +
        "  - {t: 8.0, fault: clamp_leak, active: true}\n",
        lambda recs: next(r for r in recs if r.fault).monitor == "clamp_feed"),
    # 12. the coarsest scan, the most drift, the least stall travel the cross-check accepts: the supply lost while
    #     lowering is found at once, and a healthy cycle has no false stall
    "drift_at_the_top_supply_lost_lowering": (
        "duration: 16\ndt: 0.1\nparams: {check_valve_drift_m_s: 0.0001, stall_min_travel_m: 0.000101}\nevents:\n"
        + RAISE_TO_02 + "  - {t: 8.0, cmd: lower}\n  - {t: 9.0, fault: supply_pressure_loss, active: true}\n"
        "  - {t: 11.0, fault: supply_pressure_loss, active: false}\n",
        lambda recs: next(r for r in recs if r.fault).monitor == "supply_lost"),
    # 13. B2 sticks at contact while the supply is lost mid-build-up, and the supply returns
    "b2_stuck_at_contact_with_supply_loss": (
        "duration: 12\nevents:\n  - {t: 0.5, cmd: clamp}\n  - {t: 2.1, fault: b2_stuck_closed, active: true}\n"
        "  - {t: 2.15, fault: supply_pressure_loss, active: true}\n"
        "  - {t: 2.5, fault: supply_pressure_loss, active: false}\n  - {t: 4.0, cmd: reset}\n"
        "  - {t: 5.0, cmd: clamp}\n  - {t: 8.0, cmd: raise}\n",
        lambda recs: max(r.position_m for r in recs) == 0.0 or all(r.clamped for r in recs if r.position_m > 0)),
    # 14. the Y2 coil opens and a seal leaks, with the load up: a double fault; the pump cannot make up for it
    "y2_coil_open_and_leak_at_height": (
        "duration: 14\nevents:\n" + RAISE_TO_02 + "  - {t: 8.0, fault: y2_coil_open, active: true}\n"
        "  - {t: 8.0, fault: clamp_leak, active: true}\n",
        lambda recs: next(r for r in recs if r.fault).monitor == "clamp_feed"),
    # 15. X1 freezes mid-raise, power is lost and returns, the operator resets, clamps and lowers
    "x1_frozen_then_power_cycle": (
        "duration: 20\nevents:\n  - {t: 0.5, cmd: clamp}\n  - {t: 3.0, cmd: raise}\n"
        "  - {t: 4.0, fault: x1_frozen, active: true}\n  - {t: 4.2, fault: power_loss, active: true}\n"
        "  - {t: 5.0, fault: power_loss, active: false}\n  - {t: 6.0, cmd: reset}\n  - {t: 6.5, cmd: clamp}\n"
        "  - {t: 8.0, cmd: lower}\n  - {t: 16.0, cmd: release}\n",
        lambda recs: next(r for r in recs if r.t >= 16.0).refused is not None),
    # 16. an overloaded raise at home, then the lowering that undoes it is cut by a supply blip: the count stays
    "overload_undo_cut_by_supply_blip": (
        "duration: 14\nevents:\n  - {t: 0.0, fault: overload, active: true}\n  - {t: 0.5, cmd: clamp}\n"
        "  - {t: 3.0, cmd: raise}\n  - {t: 4.0, cmd: reset}\n  - {t: 4.5, cmd: clamp}\n  - {t: 6.0, cmd: lower}\n"
        "  - {t: 6.15, fault: supply_pressure_loss, active: true}\n"
        "  - {t: 6.3, fault: supply_pressure_loss, active: false}\n  - {t: 7.0, cmd: reset}\n"
        "  - {t: 7.5, cmd: clamp}\n  - {t: 9.0, cmd: release}\n",
        lambda recs: next(r for r in recs if r.t >= 9.0).refused.startswith("release refused: Y1 ran 0.50 s")),
    # 17. P2 freezes at full pressure while a release vents: the release must not complete on B2 alone
    "p2_frozen_during_release": (
        "duration: 16\nevents:\n" + RAISE_TO_02 + "  - {t: 8.0, cmd: lower}\n  - {t: 11.9, fault: p2_frozen, active: true}\n"
        "  - {t: 12.0, cmd: release}\n",
        lambda recs: any(r.monitor in ("clamp_discrepancy", "release_watchdog") for r in recs)),
    # 18. supply lost and back within one scan at the scan raising starts, on the coarsest scan
    "supply_blip_at_raise_start_coarse": (
        "duration: 10\ndt: 0.1\nevents:\n  - {t: 0.5, cmd: clamp}\n  - {t: 3.0, cmd: raise}\n"
        "  - {t: 3.0, fault: supply_pressure_loss, active: true}\n"
        "  - {t: 3.1, fault: supply_pressure_loss, active: false}\n",
        lambda recs: next(r for r in recs if r.t > 3.05).monitor == "supply_lost"),
    # 19. a chattering B2 while held at height after a stop, then an E-stop and a reset; locked, B2 bouncing open is
    # the hold monitor's second channel (the reset is refused with the load up), so YN1 runs only in the lowering
    # home from FAULT_HOLD, with the clamps fed
    "b2_chatter_held_at_height": (
        "duration: 14\nevents:\n" + RAISE_TO_02 + "  - {t: 8.0, fault: b2_chatter, active: true}\n"
        "  - {t: 9.0, estop: true}\n  - {t: 9.5, estop: false}\n  - {t: 10.0, cmd: reset}\n"
        "  - {t: 10.5, cmd: clamp}\n  - {t: 11.5, cmd: lower}\n",
        lambda recs: all(r.state == "FAULT_LOWERING" and r.y2 and r.pump for r in recs if r.t > 8.0 and r.yn1)),
    # 20. the clamp time constant at the top of its range (a slow build-up) with the feed time it then needs
    "slow_clamp_build_up": (
        "duration: 25\nparams: {clamp_tau_s: 1.0, clamp_feed_time_s: 0.8}\nevents:\n  - {t: 0.5, cmd: clamp}\n"
        "  - {t: 8.0, cmd: raise}\n  - {t: 12.0, cmd: stop}\n  - {t: 13.0, cmd: lower}\n  - {t: 20.0, cmd: release}\n",
        lambda recs: recs[-1].state == "UNCLAMPED" and not any(r.fault for r in recs)),
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_an_adversarial_scenario_holds(name: str) -> None:
    text, check = CASES[name]
    scenario = parse_scenario(text, source=name)
    recs = list(run(scenario))  # the product's invariants, every scan
    assert judge(recs, scenario.params, _events(text)) == []
    assert check(recs), name


def test_there_are_at_least_fifteen() -> None:
    assert len(CASES) >= 15
