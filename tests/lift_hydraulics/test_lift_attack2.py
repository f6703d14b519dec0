"""A second hostile user's scenarios against issue 27's lift as it stands on main (787aa7a), branch attack-27c.

Each test is a scenario a user could write for ``lift-scenario`` (or a ``--params-file``). Every scan is judged on the
plant's physical fields, by this file's own reading of them: position, clamp travel, the clamp force mu p A n against
the load's weight m g, the coils and the pump as driven, the injected faults and the E-stop *input*; never on what
the logic believes. The product's invariants run too (``run(..., check=True)``) in the tests that hold.

Tests marked ``xfail(strict=True)`` are findings: they fail on today's code, and must be unmarked once fixed. The
others hold and stay as regression tests. The known open hazard (a FAULT reaction with the load up stops the pump so
that a fed leak loses the hold at height, and a reset clears that report: ``OPEN_HOLD_AT_HEIGHT`` in
``test_lift_attack.py``) is left out; none of the scenarios here needs it to fail.
"""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from . import scenario_cli

from lift_hydraulics.errors import ScenarioError
from lift_hydraulics.interlock import Command
from lift_hydraulics.lift_params import LiftParams
from lift_hydraulics.scenario import Scenario, parse_scenario, run

G = 9.80665
CLAMP = "  - {t: 0.5, cmd: clamp}\n"
RAISE_TO_02 = CLAMP + "  - {t: 3.0, cmd: raise}\n  - {t: 7.0, cmd: stop}\n"  # 4 s of raising: 0.204 m
DOUBLE_HOME = "  - {t: 0.0, fault: a1_stuck_closed, active: true}\n  - {t: 0.0, fault: x1_frozen, active: true}\n"
_STARTS = {Command.CLAMP, Command.RELEASE, Command.RAISE, Command.LOWER}


# --- the test's own reading of the physical fields ---------------------------------------------------------------
def force_n(r, p: LiftParams) -> float:
    """The clamps' friction force on the workpiece, N: mu p A n with the pads in contact, else nothing."""
    area_m2 = math.pi * p.clamp_bore_m**2 / 4.0
    return p.clamp_friction * r.clamp_pressure_pa * area_m2 * p.clamp_count if r.clamp_travel >= 1.0 else 0.0


def holds(r, p: LiftParams) -> bool:
    return force_n(r, p) >= p.load_kg * G


def driven(r) -> bool:
    return r.y1 or r.yn1 or r.y2 or r.yn2 or r.pump


def scan_of(t: float, dt: float) -> int:
    """The first scan at or after ``t``."""
    return math.ceil(t / dt - 1e-9)


def judge(scenario: Scenario, recs: list) -> list[str]:
    """What this file's reading of the physical fields finds wrong in a run (empty: nothing).

    The load moves (beyond the declared creep) only while the clamps hold it before and after the scan; the clamps
    open only at or below the safe height; a release runs only at or below it; the load goes down only with YN1
    driven and powered; the hold is never lost above the safe height with no fault reported (powered); from an
    E-stop input, or a loss of control power, nothing is driven, travels or moves until a reset (powered, button
    released) and then a new command; from a supply return likewise until a new command."""
    p = scenario.params
    dt = p.scan_dt_s
    creep = p.check_valve_drift_m_s * dt + 1e-12
    need = p.load_kg * G
    at: dict[int, list] = {}
    for e in scenario.events:
        at.setdefault(scan_of(e.t, dt), []).append(e)
    wrong: list[str] = []
    estop = power = supply_back = False
    estop_wait = power_wait = False  # reset given, no new command yet
    for k, (a, b) in enumerate(zip(recs, recs[1:], strict=False)):
        here = at.get(k, [])
        powered = "power_loss" not in a.faults
        pressed = [c for e in here for c in e.commands]
        new = powered and any(c in _STARTS for c in pressed) and Command.ESTOP not in pressed
        reset = powered and Command.RESET in pressed and Command.ESTOP not in pressed and not a.estop
        if a.estop:
            estop = True
        if not powered:
            power = True
        if k and "supply_pressure_loss" in recs[k - 1].faults and "supply_pressure_loss" not in a.faults:
            supply_back = True
        if reset and estop and a.state in ("HELD", "UNCLAMPED"):
            estop, estop_wait = False, True
        if reset and power and a.state in ("HELD", "UNCLAMPED"):
            power, power_wait = False, True
        if new:
            estop_wait = power_wait = supply_back = False
        moved = abs(b.position_m - a.position_m) > creep
        anything = driven(a) or moved or b.clamp_travel != a.clamp_travel
        if moved and not (force_n(a, p) >= need and force_n(b, p) >= need):
            wrong.append(f"{a.t:.2f} s: the load moved {a.position_m:.4f} -> {b.position_m:.4f} m unheld")
        if b.clamp_travel < a.clamp_travel and a.position_m > p.release_safe_height_m:
            wrong.append(f"{a.t:.2f} s: the clamps opened {a.position_m:.4f} m up")
        if a.state == "RELEASING" and a.position_m > p.release_safe_height_m:
            wrong.append(f"{a.t:.2f} s: releasing {a.position_m:.4f} m up")
        if a.position_m - b.position_m > creep and not (a.yn1 and powered):
            wrong.append(f"{a.t:.2f} s: the load went down without YN1")
        if b.position_m > p.release_safe_height_m and force_n(b, p) < need and b.fault is None and a.fault is None:
            if "power_loss" not in b.faults:
                wrong.append(f"{b.t:.2f} s: hold lost {b.position_m:.4f} m up, nothing reported")
        if (estop or estop_wait) and anything:
            wrong.append(f"{a.t:.2f} s: driven or moving after an E-stop input ({a.state})")
        elif (power or power_wait) and anything:
            wrong.append(f"{a.t:.2f} s: driven or moving after a loss of control power ({a.state})")
        elif supply_back and anything:
            wrong.append(f"{a.t:.2f} s: driven or moving after the supply returned, no new command ({a.state})")
    return wrong


def records(text: str, *, check: bool = True) -> tuple[Scenario, list]:
    """The scenario and its scans; ``check``: the product's invariants on every scan as well."""
    scenario = parse_scenario(text, source="attack2")
    return scenario, list(run(scenario, check=check))


def at(recs, t: float):
    return min(recs, key=lambda r: abs(r.t - t))


def cli(tmp_path: Path, content: str | bytes, *extra: str) -> tuple[int, str, str]:
    """lift-scenario in this process, as its console script calls it: exit code, stdout, stderr."""
    return scenario_cli.cli(tmp_path, content, *extra, name="attack2.yaml")


def params_file(tmp_path: Path, text: str) -> str:
    path = tmp_path / "params.yaml"
    path.write_text(text)
    return str(path)


def refused_in_one_line(code: int, err: str) -> bool:
    return code == 2 and err.startswith("lift-scenario: error: ") and err.count("\n") == 1 and "Traceback" not in err


# =================================================================================================================
# Findings: each fails on today's code
# =================================================================================================================

# --- F1. item 1: a leak present before the raise is not found before the stop that exposes it -------------------
LEAK_BEFORE_RAISE = (
    "duration: 7\nparams: {inject_faults: clamp_leak, clamp_leak_pressure_ratio: 0.928, clamp_feed_time_s: 2.0}\n"
    "events:\n" + CLAMP + "  - {t: 2.7, cmd: raise}\n"
)


@pytest.mark.parametrize("stop", ["  - {t: 4.0, estop: true}\n", "  - {t: 4.0, fault: power_loss, active: true}\n"])
def test_a_leak_present_before_the_raise_is_found_before_the_load_leaves_home(stop: str) -> None:
    """A seal leaks from t = 0 (``inject_faults``) with ``clamp_leak_pressure_ratio`` 0.928 and ``clamp_feed_time_s``
    2.0, both inside their declared ranges. Fed, the pressure settles at 3.248 MPa, above B2's 3.2 MPa set point but
    below the fed monitor's 3.35 MPa: B2 and P2 make, CLAMPED at 2.60 s, and the raise at 2.7 s is accepted (the fed
    monitor needs 2.0 s below 3.35 MPa and has had 0.1 s). An E-stop (or a power loss) at 4.0 s, 0.066 m up, stops the
    pump with the leak still unreported; locked, the chambers empty at 5 s: the hold margin is reported 0.96 s later
    (in ESTOP) and the hold is lost at 5.44 s, 0.066 m up. Undisturbed the fed monitor would have latched at 4.60 s,
    0.097 m up. Issue 27 item 1: a leak anywhere in the declared range is detected before an E-stop or a stop could
    expose it. The leak was there, and the fed pressure short of 3.35 MPa, before the load left home; a raise that
    waits for P2 at the regulated pressure (the feed time) would never lift it."""
    scenario, recs = records(LEAK_BEFORE_RAISE + stop, check=False)
    p = scenario.params
    assert p.clamp_leak_pressure_ratio * p.clamp_supply_pressure_pa > p.b2_set_pa  # the leak confirms the clamps
    left_home = next((r for r in recs if r.position_m > p.release_safe_height_m), None)
    if left_home is None:  # the raise waited for the fed pressure: the load never left home
        return
    first_report = next((r for r in recs if r.fault is not None), None)
    lost = next((r for r in recs if r.position_m > p.release_safe_height_m and not holds(r, p)), None)
    assert first_report is not None and first_report.t <= left_home.t, (
        f"the load left the safe height at {left_home.t:.2f} s with the leak unreported; first report "
        f"{first_report and (round(first_report.t, 2), first_report.state, first_report.monitor)}; hold lost "
        f"{lost and (round(lost.t, 2), round(lost.position_m, 4))}"
    )


def test_a_leak_present_before_a_fast_raise_is_found_before_the_load_leaves_home() -> None:
    """The same leak (ratio 0.928, present from t = 0) at the default ``clamp_feed_time_s`` (0.2 s), with
    ``supply_flow_m3_s`` at the top of its declared range (0.01 m^3/s: the raise runs at 1.27 m/s). CLAMPED at
    2.60 s, the raise at 2.7 s is accepted; the fed monitor would latch at 2.80 s with the load 0.127 m up. An E-stop
    at 2.75 s, 0.064 m up, comes first: the leak is still unreported, the hold margin is reported 0.96 s later and
    the hold is lost at 4.18 s, 0.064 m up."""
    scenario, recs = records(
        "duration: 5\nparams: {inject_faults: clamp_leak, clamp_leak_pressure_ratio: 0.928, supply_flow_m3_s: 0.01}\n"
        "events:\n" + CLAMP + "  - {t: 2.7, cmd: raise}\n  - {t: 2.75, estop: true}\n",
        check=False,
    )
    p = scenario.params
    left_home = next((r for r in recs if r.position_m > p.release_safe_height_m), None)
    if left_home is None:  # the raise waited for the fed pressure
        return
    first_report = next((r for r in recs if r.fault is not None), None)
    lost = next((r for r in recs if r.position_m > p.release_safe_height_m and not holds(r, p)), None)
    assert first_report is not None and first_report.t <= left_home.t, (
        f"left the safe height at {left_home.t:.2f} s, leak first reported "
        f"{first_report and (round(first_report.t, 2), first_report.state)}, hold lost "
        f"{lost and (round(lost.t, 2), round(lost.position_m, 4))}"
    )


@pytest.mark.parametrize(("dt", "tau", "feed_s"), [(0.01, 0.1, 0.2), (0.01, 1.0, 2.0), (0.1, 1.0, 2.0)])
def test_a_healthy_raise_waits_for_the_clamp_feed_proof_and_then_starts(dt: float, tau: float, feed_s: float) -> None:
    """The cost of F1's fix on a healthy clamp, at the defaults and at the slowest clamp lag (``clamp_tau_s`` 1.0) with
    the longest feed time (2.0 s), on the finest and the coarsest scan: a raise pressed in the scan after CLAMPED is
    refused ("clamp feed not proven"); the feed is proven once P2 has reached the fed monitor's point
    (contact + tau ln(supply / margin): 3.15 s at tau 1.0) and stayed there the feed time, within two scans of that;
    a raise pressed then starts, and the cycle completes (the clamp pressure of healthy clamps tends to the regulated
    pressure, so the proof always comes)."""
    scenario, recs = records(
        f"duration: 30\ndt: {dt}\nparams: {{clamp_tau_s: {tau}, clamp_feed_time_s: {feed_s}}}\nevents:\n" + CLAMP
    )
    p = scenario.params
    clamped = next(r for r in recs if r.state == "CLAMPED").t
    proven = next(r for r in recs if r.feed_proven).t
    contact = 0.5 + p.clamps.extend_s
    fed = contact + p.clamp_tau_s * math.log(p.clamp_supply_pressure_pa / p.clamp_feed_margin_pa)
    assert proven == pytest.approx(fed + feed_s, abs=2 * dt) and proven > clamped
    raise_t = proven + 2 * dt
    events = (
        CLAMP + f"  - {{t: {clamped + dt:.2f}, cmd: raise}}\n  - {{t: {raise_t:.2f}, cmd: raise}}\n"
        f"  - {{t: {raise_t + 3:.2f}, cmd: stop}}\n  - {{t: {raise_t + 4:.2f}, cmd: lower}}\n"
        f"  - {{t: {raise_t + 10:.2f}, cmd: release}}\n"
    )
    scenario, recs = records(
        f"duration: {raise_t + 14:.2f}\ndt: {dt}\nparams: {{clamp_tau_s: {tau}, clamp_feed_time_s: {feed_s}}}\n"
        "events:\n" + events
    )
    assert (at(recs, clamped + dt).refused or "").startswith("raise refused: clamp feed not proven")
    assert at(recs, raise_t + 0.5).state == "RAISING" and max(r.position_m for r in recs) > 0.1
    assert [r.fault for r in recs if r.fault] == [] and recs[-1].state == "UNCLAMPED"
    assert judge(scenario, recs) == []


# --- F2. item 5: a parameter inside its declared range crashes the parameter checks (exit 3) --------------------
@pytest.mark.parametrize("where", ["scenario", "params_file"])
def test_a_vanishing_rod_diameter_is_refused_in_one_line(tmp_path: Path, where: str) -> None:
    """``rod_m: 1.0e-200`` is inside its declared range (> 0, <= 1). The rod's area underflows, the annulus equals the
    piston, the lower/raise speed ratio is exactly 1, and the cross-check's S >= L r / (r - 1) divides by zero:
    'internal error (a bug, please report it): ZeroDivisionError: float division by zero', exit 3, from a scenario
    and from a params file alike (the node's start-up takes the same path: only TypeError and ValueError are turned
    into a refusal). A malformed configuration is exit 2, naming the parameter."""
    if where == "scenario":
        code, _, err = cli(tmp_path, "duration: 1\nparams: {rod_m: 1.0e-200}\n")
    else:
        path = params_file(tmp_path, "lift_node:\n  ros__parameters:\n    rod_m: 1.0e-200\n")
        code, _, err = cli(tmp_path, "duration: 1\n", "--params-file", path)
    assert refused_in_one_line(code, err) and "rod_m" in err, (code, err)


# --- F3. item 5: unknown parameter names of two YAML types crash the refusal (exit 3) ----------------------------
def test_unknown_parameter_names_of_mixed_types_are_refused_in_one_line(tmp_path: Path) -> None:
    """``params: {1: 2, a: 3}``: from_mapping sorts the unknown names to name the first, and 1 < 'a' raises
    'TypeError: '<' not supported between instances of 'int' and 'str'': exit 3, an internal error. One unknown name
    alone is refused (exit 2); two of different types are a crash."""
    code, _, err = cli(tmp_path, "duration: 1\nparams: {1: 2, a: 3}\n")
    assert refused_in_one_line(code, err), (code, err)


# --- F4. item 5: an E-stop event inside the duration is dropped when the duration is not whole scans -------------
@pytest.mark.parametrize(("duration", "dt", "estop_at"), [(5.04, 0.1, 5.04), (5.05, 0.1, 5.05), (3.004, 0.01, 3.004)])
def test_an_estop_within_the_duration_is_never_dropped(duration: float, dt: float, estop_at: float) -> None:
    """``duration: 5.04`` with ``dt: 0.1``: the runner scans round(50.4) = 50 times, the last at 5.0 s, and the
    E-stop event at 5.04 s (accepted: inside [0, duration]) is never read; exit 0 with the lift RAISING, Y1 and the
    pump on in the last scan (``duration: 5.05``: round(50.5) = 50, the same; ``duration: 3.004``, ``dt: 0.01``,
    likewise). Issue 27 item 5 refused the 'events key given twice' that dropped every event; an event the file
    gives inside the duration must act, or the file must be refused (a duration in whole scans)."""
    try:
        _, recs = records(
            f"duration: {duration}\ndt: {dt}\nevents:\n" + CLAMP + "  - {t: 3.0, cmd: raise}\n"
            f"  - {{t: {estop_at}, cmd: estop}}\n",
            check=False,
        )
    except ScenarioError:  # refused: the duration must be whole scans
        return
    assert recs[-1].state == "ESTOP" and not driven(recs[-1]), (
        f"last scan {recs[-1].t:.3f} s: {recs[-1].state}, y1={recs[-1].y1}, pump={recs[-1].pump}; the E-stop at "
        f"{estop_at} s was never read"
    )


# --- F5-F7. item 5: a params file gives a lift parameter twice, or a section the graph's node takes, silently -----
def test_a_merge_key_in_a_params_file_is_refused(tmp_path: Path) -> None:
    """``lift_node: {ros__parameters: {<<: {load_kg: 100.0}, load_kg: 200.0}}``: the scenario file refuses a merge
    key (it lets a key be given twice), the params file takes it: load_kg = 200, exit 0."""
    path = params_file(tmp_path, "lift_node:\n  ros__parameters:\n    <<: {load_kg: 100.0}\n    load_kg: 200.0\n")
    code, _, err = cli(tmp_path, "duration: 0.1\n", "--params-file", path)
    assert refused_in_one_line(code, err), (code, err)


def test_a_parameter_given_in_two_sections_for_the_lift_is_refused(tmp_path: Path) -> None:
    """A params file with both ``lift_node:`` and ``/lift_node:`` (the same node) giving load_kg 100 and 200: the
    second wins (200 kg), exit 0. The scenario refuses ``load_kg`` with ``params.load_kg`` (a parameter given
    twice); the params file does not."""
    path = params_file(
        tmp_path,
        "lift_node:\n  ros__parameters:\n    load_kg: 100.0\n/lift_node:\n  ros__parameters:\n    load_kg: 200.0\n",
    )
    code, _, err = cli(tmp_path, "duration: 0.1\n", "--params-file", path)
    assert refused_in_one_line(code, err), (code, err)


def test_a_wildcard_section_for_the_lift_is_taken_or_refused(tmp_path: Path) -> None:
    """ROS 2 params files may name a node in any namespace as ``/**/lift_node`` (rclcpp/rcl node-name wildcards);
    the graph's lift node takes that section (checked with this environment's rclpy 7.1.6: ``Node('lift_node')``,
    at the root or in a namespace, started with that file has ``inject_faults`` = 'overload').
    ``lift-scenario --params-file`` reads only ``lift_node``, ``/lift_node`` and ``/**``: with
    ``/**/lift_node: {ros__parameters: {inject_faults: overload}}`` it runs at the defaults, with no fault, and
    exits 0; the node would have run overloaded. A scenario judged on other parameters than the graph's, silently."""
    path = params_file(tmp_path, "/**/lift_node:\n  ros__parameters:\n    inject_faults: overload\n")
    code, out, err = cli(tmp_path, "duration: 0.1\n", "--params-file", path)
    first = out.splitlines()[0] if out else ""
    assert refused_in_one_line(code, err) or '"faults": ["overload"]' in first, (code, err, first[:200])


# =================================================================================================================
# Regression scenarios that hold today (each adds a case the earlier files do not run)
# =================================================================================================================


# --- item 1: clamp-hold monitoring, at the ends of the leak's ranges ---------------------------------------------
def test_the_fastest_largest_leak_while_lowering_is_reported_before_the_hold_goes() -> None:
    """A seal leak at the ends of both ranges (``clamp_leak_pressure_ratio`` 0.001, ``clamp_leak_tau_s`` 1.0) begins
    while lowering from 0.204 m: even fed the pressure falls towards 3.5 kPa at 1 s. Reported while still fed and
    holding (clamp_feed or confirmation lost), before the clamp force drops below the load's weight."""
    scenario, recs = records(
        "duration: 12\nparams: {clamp_leak_pressure_ratio: 0.001, clamp_leak_tau_s: 1.0}\nevents:\n"
        + RAISE_TO_02
        + "  - {t: 8.0, cmd: lower}\n  - {t: 9.0, fault: clamp_leak, active: true}\n"
    )
    p = scenario.params
    report = next(r for r in recs if r.fault is not None)
    lost = next(r for r in recs if r.t > 9.0 and r.position_m > p.release_safe_height_m and not holds(r, p))
    assert report.monitor in ("clamp_feed", "confirmation_lost") and holds(report, p)
    assert report.t < lost.t and 9.0 < report.t < 9.5
    assert judge(scenario, recs) == []


@pytest.mark.parametrize("dt", [0.01, 0.1])
def test_a_leak_just_inside_the_visible_ratios_is_found_while_fed_on_the_slowest_feed_timer(dt: float) -> None:
    """Ratio 0.92 (B2 stays made: 3.22 MPa lies between its points) with ``clamp_feed_time_s`` at the top of its
    range (2.0 s), on the finest and the coarsest scan, CLAMPED at 0.204 m: the fed pressure reaches 3.35 MPa after
    5 ln(0.28/0.13) = 3.84 s, the monitor latches 2.0 s later, B2 still made, before the E-stop at 7.0 s after the
    leak could expose it."""
    scenario, recs = records(
        f"duration: 15.5\ndt: {dt}\nparams: {{clamp_leak_pressure_ratio: 0.92, clamp_feed_time_s: 2.0}}\nevents:\n"
        + RAISE_TO_02
        + "  - {t: 8.0, fault: clamp_leak, active: true}\n  - {t: 15.0, estop: true}\n"
    )
    report = next(r for r in recs if r.fault is not None)
    fed_s = 5.0 * math.log((3.5 - 3.22) / (3.35 - 3.22))
    assert report.monitor == "clamp_feed" and report.b2 and report.state == "FAULT"
    assert report.t == pytest.approx(8.0 + fed_s + 2.0, abs=2.5 * dt)
    assert judge(scenario, recs) == []


def test_a_leak_at_a_reclamp_from_held_at_height_is_found_while_fed() -> None:
    """E-stop at 0.204 m, reset, then a seal leaks (ratio 0.9) as the operator clamps again from HELD: CLAMPING
    from HELD has the hold monitor, and once B2 and P2 confirm (3.5 MPa trapped) the fed monitor: the sag to 3.15 MPa
    is reported while the pump feeds, with B2 still made; after it nothing moves the lift or the clamps, and with the
    load up the clamp feed is kept (FAULT_HOLD, lift-27c: Y2 and the pump, fed the leaking clamps still hold)."""
    scenario, recs = records(
        "duration: 16\nparams: {clamp_leak_pressure_ratio: 0.9}\nevents:\n"
        + RAISE_TO_02
        + "  - {t: 7.5, estop: true}\n"
        "  - {t: 7.6, estop: false}\n  - {t: 8.0, cmd: reset}\n  - {t: 8.5, fault: clamp_leak, active: true}\n"
        "  - {t: 8.5, cmd: clamp}\n"
    )
    report = next(r for r in recs if r.fault is not None)
    assert report.monitor == "clamp_feed" and report.b2 and holds(report, scenario.params)
    after = [r for r in recs if r.t > report.t]
    assert all(r.state == "FAULT_HOLD" and r.y2 and r.pump and not (r.y1 or r.yn1 or r.yn2) for r in after)
    assert all(holds(r, scenario.params) for r in after)
    assert judge(scenario, recs) == []


def test_the_heaviest_load_b2_allows_warns_and_reports_before_the_hold_goes() -> None:
    """``load_kg`` at the most B2's reset point allows (hold pressure x 1.1 = 2.8 MPa: 260.9 kg), E-stop at height,
    then a seal leak: warning and the hold-margin report come at B2's reset point, before the clamp force falls
    below the load's weight, with the load up."""
    load = 2.8e6 / 1.1 * 0.8 * math.pi * 0.02**2 / 4 * 4 / G * (1 - 1e-6)
    scenario, recs = records(
        f"duration: 14\nload_kg: {load:.6f}\nevents:\n" + RAISE_TO_02 + "  - {t: 8.0, estop: true}\n"
        "  - {t: 8.5, fault: clamp_leak, active: true}\n"
    )
    p = scenario.params
    report = next(r for r in recs if r.fault is not None)
    lost = next(r for r in recs if r.t > 8.5 and not holds(r, p))
    assert report.monitor == "hold_margin" and report.warning and holds(report, p) and report.t < lost.t
    assert judge(scenario, recs) == []


# --- item 2: every scan of Y1 counts -----------------------------------------------------------------------------
@pytest.mark.parametrize(
    "cut",
    [
        "  - {{t: {t:.2f}, cmd: estop}}\n",  # the E-stop command in the scan after the one-scan raise
        "  - {{t: {t:.2f}, fault: supply_pressure_loss, active: true}}\n"
        "  - {{t: {t2:.2f}, fault: supply_pressure_loss, active: false}}\n",
    ],
    ids=["estop", "supply"],
)
def test_one_scan_raises_cut_short_count_on_the_coarsest_scan(cut: str) -> None:
    """Both home channels failed reading home (A1 stuck closed, X1 frozen), ``dt: 0.1``: raises of one scan each, each
    cut the next scan by an E-stop command, reset and clamp again, four times: the load rises 5.1 mm a scan (0.0204 m in
    all, above the 10 mm safe height) while A1 and X1 read home, and the release is refused on 0.40 s of unmeasured
    Y1. Cut instead by a lost supply, each raise drives Y1 for two scans (the second without flow) and both count:
    after three raises (0.0153 m) the count reaches the 0.5 s stall time, the fourth raise is refused, and the
    release is refused on 0.50 s. The clamps never open."""
    cycles = ""
    for k in range(4):
        t = 3.0 + 2.0 * k
        cycles += f"  - {{t: {t:.2f}, cmd: raise}}\n" + cut.format(t=t + 0.1, t2=t + 0.3)
        cycles += f"  - {{t: {t + 0.6:.2f}, cmd: reset}}\n  - {{t: {t + 0.8:.2f}, cmd: clamp}}\n"
    scenario, recs = records(
        "duration: 13\ndt: 0.1\nevents:\n" + DOUBLE_HOME + CLAMP + cycles + "  - {t: 12.0, cmd: release}\n"
    )
    p = scenario.params
    up = at(recs, 11.9)
    assert up.a1 and up.x1_m == 0.0
    refusal = at(recs, 12.0).refused or ""
    assert refusal.startswith("release refused: Y1 ran"), refusal
    if up.position_m > p.release_safe_height_m:
        assert all(r.clamp_travel == 1.0 for r in recs if r.t > 2.5)
    assert judge(scenario, recs) == []


def test_a_lowering_cut_by_an_estop_undoes_nothing() -> None:
    """Double home fault, a 0.4 s raise (0.020 m up, A1 and X1 still home), then a lowering cut after 0.2 s by an
    E-stop (0.2 s x 4/3 < 0.4 s would not cover it anyway), reset, clamp, a second short lowering of 0.1 s: neither
    undoes the count, and the release is refused although both channels read home."""
    scenario, recs = records(
        "duration: 12\nevents:\n" + DOUBLE_HOME + CLAMP + "  - {t: 3.0, cmd: raise}\n  - {t: 3.4, cmd: stop}\n"
        "  - {t: 4.0, cmd: lower}\n  - {t: 4.2, cmd: estop}\n  - {t: 5.0, cmd: reset}\n  - {t: 5.5, cmd: clamp}\n"
        "  - {t: 8.0, cmd: lower}\n  - {t: 8.1, cmd: stop}\n  - {t: 9.0, cmd: release}\n"
    )
    assert (at(recs, 9.0).refused or "").startswith("release refused: Y1 ran 0.40 s")
    assert all(r.clamp_travel == 1.0 for r in recs if r.t > 2.5)
    assert judge(scenario, recs) == []


def test_the_longest_unmeasured_raise_is_released_only_once_physically_home() -> None:
    """``stall_time_s`` at the top of its range (2.0 s) with both home channels failed: a 1.9 s raise lifts the load
    0.097 m while A1 and X1 read home; the release is refused; a lowering runs until the count is undone (its YN1
    time past the line lag x 4/3 covers 1.9 s) and ends at home; the release is then accepted with the load
    physically home, and not before."""
    scenario, recs = records(
        "duration: 16\nparams: {stall_time_s: 2.0}\nevents:\n" + DOUBLE_HOME + CLAMP + "  - {t: 3.0, cmd: raise}\n"
        "  - {t: 4.9, cmd: stop}\n  - {t: 5.5, cmd: release}\n  - {t: 6.0, cmd: lower}\n  - {t: 10.0, cmd: release}\n"
    )
    p = scenario.params
    assert at(recs, 5.4).position_m > 0.09
    assert (at(recs, 5.5).refused or "").startswith("release refused: Y1 ran 1.90 s")
    releasing = [r for r in recs if r.state == "RELEASING"]
    assert releasing and all(r.position_m == 0.0 for r in releasing)
    assert recs[-1].state == "UNCLAMPED"
    assert judge(scenario, recs) == [] and p.stall_time_s == 2.0


def test_the_empty_platform_double_home_fault_lowering_credit_is_physical() -> None:
    """``load_kg: 0``: the empty platform needs the highest counterbalance pilot pressure, the longest line lag
    (the lowering credit's lag). A 0.45 s unmeasured raise, then lowerings of 0.30, 0.35 and 0.40 s: only a
    lowering whose credited time, past the lag at 4/3, covers 0.45 s undoes the count, and each release accepted
    finds the platform physically home."""
    scenario, recs = records(
        "duration: 14\nload_kg: 0\nevents:\n" + DOUBLE_HOME + CLAMP + "  - {t: 3.0, cmd: raise}\n"
        "  - {t: 3.45, cmd: stop}\n  - {t: 4.0, cmd: lower}\n  - {t: 4.3, cmd: stop}\n  - {t: 5.0, cmd: release}\n"
        "  - {t: 6.0, cmd: lower}\n  - {t: 6.35, cmd: stop}\n  - {t: 7.0, cmd: release}\n"
        "  - {t: 8.0, cmd: lower}\n  - {t: 8.40, cmd: stop}\n  - {t: 9.0, cmd: release}\n"
    )
    assert (at(recs, 5.0).refused or "").startswith("release refused: Y1 ran 0.45 s")
    releasing = [r for r in recs if r.state == "RELEASING"]
    assert all(r.position_m <= scenario.params.release_safe_height_m for r in releasing)
    assert judge(scenario, recs) == []


# --- item 3: drift cannot blind the stall monitor ----------------------------------------------------------------
def test_a_jam_at_height_with_the_most_drift_and_the_longest_stall_time_stalls() -> None:
    """``check_valve_drift_m_s`` 1e-4 (the top), ``stall_time_s`` 2.0 (the top) and the least stall travel the
    cross-check accepts (4.01e-4 m, just over 2 x the 0.2 mm creep): an overload jams the raise at 0.102 m; the load
    creeps down while Y1 is on, and the stall latches 2.0 s after the jam (within two scans), not later."""
    scenario, recs = records(
        "duration: 10\nparams: {check_valve_drift_m_s: 0.0001, stall_time_s: 2.0, stall_min_travel_m: 0.000401}\n"
        "events:\n" + CLAMP + "  - {t: 3.0, cmd: raise}\n  - {t: 5.0, fault: overload, active: true}\n"
    )
    report = next(r for r in recs if r.fault is not None)
    assert report.monitor == "stall" and 5.0 + 1.9 < report.t <= 5.0 + 2.0 + 0.03
    assert judge(scenario, recs) == []


def test_a_frozen_transducer_while_lowering_stalls_at_the_least_stall_travel_and_most_drift() -> None:
    """X1 freezes at 0.204 m while lowering with the most drift (1e-4 m/s) and the least stall travel the cross-check
    accepts at the default stall time (1.01e-4 m): X1 shows nothing although the load moves, and the stall latches
    0.5 s after the freeze."""
    scenario, recs = records(
        "duration: 12\nparams: {check_valve_drift_m_s: 0.0001, stall_min_travel_m: 0.000101}\nevents:\n"
        + RAISE_TO_02
        + "  - {t: 8.0, cmd: lower}\n  - {t: 9.0, fault: x1_frozen, active: true}\n"
    )
    report = next(r for r in recs if r.fault is not None)
    assert report.monitor == "stall" and report.t == pytest.approx(9.5, abs=0.021)
    assert judge(scenario, recs) == []


# --- item 4: no unexpected start-up after a supply or power return -----------------------------------------------
def test_a_raise_pressed_while_clamping_does_not_start_when_the_clamps_confirm() -> None:
    """``raise`` at 1.0 s while the clamps still stroke: refused (not confirmed). The clamps confirm at 2.6 s: Y1 must
    not be driven then (a held request taken later would be an unexpected start)."""
    scenario, recs = records("duration: 6\nevents:\n" + CLAMP + "  - {t: 1.0, cmd: raise}\n")
    assert (at(recs, 1.0).refused or "").startswith("raise refused")
    assert recs[-1].state == "CLAMPED" and not any(r.y1 for r in recs)
    assert max(r.position_m for r in recs) == 0.0
    assert judge(scenario, recs) == []


def test_supply_lost_and_back_while_lowering_then_a_reset_moves_nothing() -> None:
    """Supply lost for 50 ms while lowering at 0.15 m, then back; the operator resets (no new command): FAULT, then
    HELD; nothing is driven and the load does not move, until the clamp command at 11.0 s."""
    scenario, recs = records(
        "duration: 13\nevents:\n" + RAISE_TO_02 + "  - {t: 8.0, cmd: lower}\n"
        "  - {t: 8.7, fault: supply_pressure_loss, active: true}\n"
        "  - {t: 8.75, fault: supply_pressure_loss, active: false}\n  - {t: 9.5, cmd: reset}\n"
        "  - {t: 11.0, cmd: clamp}\n"
    )
    still = at(recs, 8.72).position_m
    assert all(not driven(r) and abs(r.position_m - still) < 1e-5 for r in recs if 8.72 <= r.t < 11.0)
    assert at(recs, 10.0).state == "HELD" and at(recs, 12.5).state == "CLAMPED"
    assert judge(scenario, recs) == []


def test_supply_and_power_lost_together_and_back_in_either_order_move_nothing() -> None:
    """Raising at 0.1 m: the supply and control power are lost in the same scan; the supply returns while the power
    is still off, then the power returns, and a reset: nothing moves until the clamp; then, with the supply lost
    again at the clamp, the lost supply is found in a scan and nothing moves."""
    scenario, recs = records(
        "duration: 14\nevents:\n" + CLAMP + "  - {t: 3.0, cmd: raise}\n"
        "  - {t: 5.0, fault: supply_pressure_loss, active: true}\n  - {t: 5.0, fault: power_loss, active: true}\n"
        "  - {t: 6.0, fault: supply_pressure_loss, active: false}\n  - {t: 7.0, fault: power_loss, active: false}\n"
        "  - {t: 8.0, cmd: reset}\n  - {t: 9.0, fault: supply_pressure_loss, active: true}\n"
        "  - {t: 9.5, cmd: clamp}\n  - {t: 11.0, fault: supply_pressure_loss, active: false}\n"
    )
    still = at(recs, 5.0).position_m
    assert all(abs(r.position_m - still) < 1e-5 for r in recs if r.t >= 5.0)
    assert next(r for r in recs if r.t > 9.5 and r.fault).monitor == "supply_lost"
    assert judge(scenario, recs) == []


def test_power_lost_in_the_scan_the_clamps_confirm_moves_nothing_on_return() -> None:
    """Control power drops in the scan the clamps confirm (2.60 s) and returns 10 ms later: POWER_RESTORED drives
    nothing; a raise given before the reset is refused; after the reset nothing moves until a clamp and a raise."""
    scenario, recs = records(
        "duration: 9\nevents:\n" + CLAMP + "  - {t: 2.6, fault: power_loss, active: true}\n"
        "  - {t: 2.61, fault: power_loss, active: false}\n  - {t: 3.0, cmd: raise}\n  - {t: 4.0, cmd: reset}\n"
        "  - {t: 4.5, cmd: raise}\n  - {t: 5.0, cmd: clamp}\n  - {t: 6.0, cmd: raise}\n  - {t: 7.0, cmd: stop}\n"
    )
    assert at(recs, 2.6).state in ("POWER_OFF", "CLAMPED")
    assert all(not driven(r) for r in recs if 2.61 <= r.t < 5.0)
    assert at(recs, 6.9).position_m > 0.03
    assert judge(scenario, recs) == []


def test_an_estop_pressed_through_a_power_return_blocks_the_reset() -> None:
    """The E-stop button pressed at height while control power is off and still pressed when it returns: ESTOP from
    the second powered scan; the reset at 8.0 s (button pressed) is refused; after the release and a reset, HELD;
    nothing is driven until the clamp."""
    scenario, recs = records(
        "duration: 12\nevents:\n" + RAISE_TO_02 + "  - {t: 7.5, fault: power_loss, active: true}\n"
        "  - {t: 7.6, estop: true}\n  - {t: 7.8, fault: power_loss, active: false}\n  - {t: 8.0, cmd: reset}\n"
        "  - {t: 9.0, estop: false}\n  - {t: 9.5, cmd: reset}\n  - {t: 10.0, cmd: clamp}\n"
    )
    assert at(recs, 7.85).state == "ESTOP" and (at(recs, 8.0).refused or "").startswith("reset refused")
    assert at(recs, 9.8).state == "HELD" and all(not driven(r) for r in recs if 7.5 <= r.t < 10.0)
    assert judge(scenario, recs) == []


def test_an_estop_pressed_and_released_while_the_power_is_off_still_needs_a_reset() -> None:
    """The button pressed and released while control power is off at height (the press is the operator's input,
    even if the PLC is dark): after the return nothing moves until a reset and a new command."""
    scenario, recs = records(
        "duration: 12\nevents:\n" + RAISE_TO_02 + "  - {t: 7.5, fault: power_loss, active: true}\n"
        "  - {t: 7.6, estop: true}\n  - {t: 7.7, estop: false}\n  - {t: 7.8, fault: power_loss, active: false}\n"
        "  - {t: 8.5, cmd: lower}\n  - {t: 9.0, cmd: reset}\n  - {t: 9.5, cmd: clamp}\n  - {t: 11.0, cmd: lower}\n"
    )
    assert (at(recs, 8.5).refused or "").startswith("lower refused")
    assert all(not driven(r) for r in recs if 7.5 <= r.t < 9.5)
    assert at(recs, 11.9).position_m < at(recs, 10.9).position_m - 0.01
    assert judge(scenario, recs) == []


def test_a_reset_in_the_scan_the_power_returns_is_refused() -> None:
    """The reset pressed in the very scan control power returns: refused (the latch of that scan), so the lift stays
    in POWER_RESTORED; a clamp a scan later is refused too."""
    scenario, recs = records(
        "duration: 8\nevents:\n" + RAISE_TO_02 + "  - {t: 7.2, fault: power_loss, active: true}\n"
        "  - {t: 7.5, fault: power_loss, active: false}\n  - {t: 7.5, cmd: reset}\n  - {t: 7.51, cmd: clamp}\n"
    )
    assert (at(recs, 7.5).refused or "").startswith("reset refused")
    assert all(r.state == "POWER_RESTORED" and not driven(r) for r in recs if r.t >= 7.5)
    assert judge(scenario, recs) == []


def test_supply_lost_at_the_first_scan_of_a_release_at_home_cancels_it_for_good() -> None:
    """At home after a lowering, the supply goes in the scan the release starts and returns 0.3 s later: the release
    is cancelled (supply lost), the clamps stay where they were, and they do not go on venting or retracting after
    the supply returns nor after a reset; only the new release moves them."""
    scenario, recs = records(
        "duration: 20\nevents:\n" + RAISE_TO_02 + "  - {t: 8.0, cmd: lower}\n  - {t: 12.0, cmd: release}\n"
        "  - {t: 12.0, fault: supply_pressure_loss, active: true}\n"
        "  - {t: 12.3, fault: supply_pressure_loss, active: false}\n  - {t: 13.0, cmd: reset}\n"
        "  - {t: 15.0, cmd: release}\n"
    )
    frozen = at(recs, 12.05)
    assert all(r.clamp_travel == frozen.clamp_travel for r in recs if 12.05 <= r.t < 15.0)
    assert recs[-1].state == "UNCLAMPED" and recs[-1].clamp_travel == 0.0
    assert judge(scenario, recs) == []


# --- combined faults ---------------------------------------------------------------------------------------------
def test_y2_coil_open_found_at_a_reclamp_from_held_while_the_checks_hold() -> None:
    """The Y2 coil opens while held at height after an E-stop; reset and clamp again from HELD: the pilot checks keep
    3.5 MPa trapped, so B2 and P2 confirm and the lift may be lowered home on the locked clamps (they hold
    throughout); at the next clamp from open clamps the dead coil is found by the clamp watchdog, before any raise."""
    scenario, recs = records(
        "duration: 25\nevents:\n"
        + RAISE_TO_02
        + "  - {t: 7.5, cmd: estop}\n  - {t: 7.8, fault: y2_coil_open, active: true}\n"
        "  - {t: 8.0, cmd: reset}\n  - {t: 8.5, cmd: clamp}\n  - {t: 10.0, cmd: lower}\n  - {t: 15.0, cmd: release}\n"
        "  - {t: 18.0, cmd: clamp}\n  - {t: 24.0, cmd: raise}\n"
    )
    p = scenario.params
    assert all(holds(r, p) for r in recs if r.position_m > p.release_safe_height_m)
    report = next(r for r in recs if r.t > 18.0 and r.fault)
    assert report.monitor == "clamp_watchdog"
    assert max(r.position_m for r in recs if r.t > 15.0) <= at(recs, 15.0).position_m <= p.release_safe_height_m
    assert judge(scenario, recs) == []


def test_p2_frozen_made_and_b2_chatter_at_height_stop_with_the_hold() -> None:
    """Two channel faults at height, CLAMPED at 0.204 m: P2 freezes at 3.5 MPa, then B2 chatters. The confirmation
    drops with B2's first open scan: FAULT; the clamps keep their trapped pressure and hold; the raise and lower
    pressed afterwards are refused."""
    scenario, recs = records(
        "duration: 12\nevents:\n" + RAISE_TO_02 + "  - {t: 7.5, fault: p2_frozen, active: true}\n"
        "  - {t: 8.0, fault: b2_chatter, active: true}\n  - {t: 9.0, cmd: lower}\n  - {t: 10.0, cmd: raise}\n"
    )
    p = scenario.params
    report = next(r for r in recs if r.fault)
    assert report.t <= 8.03 and all(holds(r, p) for r in recs if r.t > 3.0)
    assert all(not (r.y1 or r.yn1) for r in recs if r.t > report.t)
    assert judge(scenario, recs) == []


def test_x1_frozen_at_height_then_a1_stuck_closed_never_releases_up() -> None:
    """X1 freezes at 0.204 m (held), then A1 sticks closed: the home channels disagree at once (A1 made, X1 far up):
    FAULT; after a reset and a clamp, lowerings stall on the frozen X1 one after another and bring the load home in
    steps; the release stays refused (the home error never clears with A1 stuck made), and the clamps never open."""
    scenario, recs = records(
        "duration: 24\nevents:\n" + RAISE_TO_02 + "  - {t: 7.5, fault: x1_frozen, active: true}\n"
        "  - {t: 8.0, fault: a1_stuck_closed, active: true}\n"
        + "".join(
            f"  - {{t: {t:.1f}, cmd: reset}}\n  - {{t: {t + 0.2:.1f}, cmd: clamp}}\n"
            f"  - {{t: {t + 0.5:.1f}, cmd: lower}}\n"
            for t in (9.0, 11.0, 13.0, 15.0, 17.0, 19.0)
        )
        + "  - {t: 22.0, cmd: reset}\n  - {t: 22.2, cmd: clamp}\n  - {t: 23.0, cmd: release}\n"
    )
    assert next(r for r in recs if r.fault).monitor == "home_discrepancy"
    assert (at(recs, 23.0).refused or "").startswith("release refused")
    assert all(r.clamp_travel == 1.0 for r in recs if r.t > 2.5)
    assert judge(scenario, recs) == []


def test_overload_and_a_supply_blip_at_the_top_of_the_stroke() -> None:
    """Raised to the end of stroke (top band) on the largest flow the main pump may have: the overload appears at
    the top and the supply blips for one scan: nothing moves up, the load stays held, and the lost supply is found in
    the next scan."""
    scenario, recs = records(
        "duration: 10\nparams: {supply_flow_m3_s: 0.001}\nevents:\n" + CLAMP + "  - {t: 3.0, cmd: raise}\n"
        "  - {t: 7.5, cmd: stop}\n  - {t: 8.0, fault: overload, active: true}\n  - {t: 8.0, cmd: raise}\n"
        "  - {t: 8.3, fault: supply_pressure_loss, active: true}\n"
        "  - {t: 8.31, fault: supply_pressure_loss, active: false}\n"
    )
    p = scenario.params
    assert at(recs, 7.9).position_m >= p.stroke_m - p.top_band_m
    assert all(holds(r, p) for r in recs if r.position_m > p.release_safe_height_m)
    assert judge(scenario, recs) == []


# --- parameter ends: a healthy cycle, judged on the plant ---------------------------------------------------------
HEALTHY = (
    CLAMP + "  - {t: RAISE_T, cmd: raise}\n  - {t: STOP_T, cmd: stop}\n  - {t: LOWER_T, cmd: lower}\n"
    "  - {t: RELEASE_T, cmd: release}\n"
)


@pytest.mark.parametrize(
    ("name", "params", "times"),
    [
        (
            "slow_lags_coarse_scan",
            "{clamp_tau_s: 1.0, clamp_feed_time_s: 0.9, line_tau_s: 0.5, stall_time_s: 1.2, "
            "b2_on_delay_s: 1.0, clamp_timeout_factor: 1.2, lower_timeout_factor: 1.2}",
            # CLAMPED at 5.5 s; at the slowest clamp lag the feed is proven at 6.1 s (P2 at 3.35 MPa, then 0.9 s):
            # a raise needs it (F1), so the user raises at 6.5 s.
            (6.5, 9.0, 10.0, 17.0),
        ),
        (
            "wide_bands_at_the_top",
            "{x1_tolerance_m: 0.005, a1_made_below_m: 0.005, release_safe_height_m: 0.05, "
            "home_discrepancy_s: 0.5, clamp_discrepancy_s: 0.5, p2_tolerance_pa: 400000.0, "
            "clamp_feed_margin_pa: 450000.0}",
            (3.0, 6.0, 7.0, 12.0),
        ),
        (
            "short_stroke_fast_pump",
            "{stroke_m: 0.05, supply_flow_m3_s: 0.002, top_band_m: 0.002, working_height_m: 0.04, stall_time_s: 0.25}",
            (3.0, 3.5, 4.0, 6.0),
        ),
    ],
)
def test_a_healthy_cycle_at_range_ends_raises_lowers_and_releases_safely(name: str, params: str, times) -> None:
    """The automatic cycle a user writes, with parameters at the ends of their declared ranges (each set accepted by
    the cross-checks): the plant stays safe every scan and the cycle completes: no false stall, watchdog or
    discrepancy, the load home and the clamps open at the end."""
    raise_t, stop_t, lower_t, release_t = times
    dt = "0.1" if name == "slow_lags_coarse_scan" else "0.01"
    events = HEALTHY
    for key, value in (("RAISE_T", raise_t), ("STOP_T", stop_t), ("LOWER_T", lower_t), ("RELEASE_T", release_t)):
        events = events.replace(key, str(value))
    text = f"duration: {release_t + 5}\ndt: {dt}\nparams: {params}\nevents:\n" + events
    scenario, recs = records(text)
    assert [r.fault for r in recs if r.fault] == [] and recs[-1].state == "UNCLAMPED"
    assert max(r.position_m for r in recs) > 0.02 and recs[-1].position_m <= scenario.params.a1_made_below_m
    assert judge(scenario, recs) == []


# --- hostile input that holds ------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("content", "expect"),
    [
        ("duration: 1\nparams: {rod_m: 0.2}\n", "rod_m"),  # rod wider than the bore
        ("duration: 1\nparams: {clamp_count: 4.0}\n", "clamp_count"),  # an integer parameter given a float
        ("duration: 1\nparams: {clamp_count: true}\n", "clamp_count"),  # a boolean is no integer
        ("duration: 1\nevents:\n  - {t: 0.5, estop: 1}\n", "estop"),
        ("duration: 1\nevents:\n  - {t: 0.5, fault: clamp_leak, active: 1}\n", "active"),
        ("duration: 1\nevents:\n  - {t: 0.5, cmd: [raise, 7]}\n", "cmd"),
        ("duration: 1\nevents:\n  - !!binary aGVsbG8=\n", "event"),
        ("duration: 2001-12-14\n", "duration"),
        ("duration: 1\nparams: {inject_faults: 'overload,,power loss'}\n", "power loss"),
    ],
)
def test_more_hostile_scenario_text_is_refused_in_one_line(tmp_path: Path, content: str, expect: str) -> None:
    code, _, err = cli(tmp_path, content)
    assert refused_in_one_line(code, err) and expect in err, (code, err)
