"""A hostile user's scenarios against the issue 27 lift (branch attack-27): each test fails on the code it attacks.

Every scan is judged on the plant's physical fields (position, clamp travel and pressure against the pressure the
load needs, m g / (mu A n), the coils the PLC drives), never on what the logic believes. Each test states the
scenario, what the plant did (times and values from a run on lift-27 at 351c629) and what a safe lift must do.
"""

from __future__ import annotations

import contextlib
import io
import math
from pathlib import Path

import pytest

from lift_hydraulics.lift_params import LiftParams
from lift_hydraulics.scenario import parse_scenario, run

G = 9.80665
RAISE_TO_02 = "  - {t: 0.5, cmd: clamp}\n  - {t: 3.0, cmd: raise}\n  - {t: 7.0, cmd: stop}\n"  # 4 s: 0.204 m


def force_n(r, p: LiftParams) -> float:
    """The clamps' friction force on the workpiece, N: mu p A n in contact, else nothing."""
    area = math.pi * p.clamp_bore_m ** 2 / 4.0
    return p.clamp_friction * r.clamp_pressure_pa * area * p.clamp_count if r.clamp_travel >= 1.0 else 0.0


def unheld_up(recs, p: LiftParams) -> list[tuple[float, float, float]]:
    """(t, position m, clamp pressure MPa) of every scan with the load above the safe height and the clamp force
    below its weight."""
    need = p.load_kg * G
    return [(round(r.t, 3), round(r.position_m, 4), round(r.clamp_pressure_pa / 1e6, 3)) for r in recs
            if r.position_m > p.release_safe_height_m and force_n(r, p) < need]


def driven(r) -> bool:
    return r.y1 or r.yn1 or r.y2 or r.yn2 or r.pump


def records(text: str, *, check: bool = False) -> tuple[LiftParams, list]:
    scenario = parse_scenario(text, source="attack")
    return scenario.params, list(run(scenario, check=check))


from .scenario_cli import cli  # noqa: E402 - lift-scenario in this process


# --- 1. stop and start pressed together: the start wins ---------------------------------------------------------

@pytest.mark.parametrize("pressed", ["[stop, raise]", "[raise, stop]", "[stop, lower]"])
def test_stop_pressed_with_a_motion_command_stops_the_lift(pressed: str) -> None:
    """IEC 60204-1 9.2.5.3: a stop overrides the start it is pressed with. ``cmd: [stop, raise]`` at 0.051 m
    (clamped, stopped) issues stop, then raise a scan later: Y1 from 5.01 s, the load raised to 0.203 m by 8 s."""
    p, recs = records("duration: 8\nevents:\n  - {t: 0.5, cmd: clamp}\n  - {t: 3.0, cmd: raise}\n"
                      f"  - {{t: 4.0, cmd: stop}}\n  - {{t: 5.0, cmd: {pressed}}}\n")
    at_5 = next(r for r in recs if r.t >= 5.0 - 1e-9)
    after = [r for r in recs if r.t >= 5.0 - 1e-9]
    moving = [(round(r.t, 2), r.state) for r in after if r.y1 or r.yn1]
    assert moving == [], f"stop pressed with a motion: {moving[:3]} ... load {at_5.position_m:.4f} -> " \
                         f"{after[-1].position_m:.4f} m"
    assert abs(after[-1].position_m - at_5.position_m) <= 1e-4


# --- 2. E-stop and reset pressed together: the reset is taken ---------------------------------------------------

def test_a_reset_pressed_together_with_the_estop_is_no_reset() -> None:
    """SF_EmergencyStop: the reset is a rising edge after the E-stop input has returned; a reset present with the
    E-stop is an error, never the reset. ``cmd: [estop, reset, clamp]`` at 0.204 m: ESTOP at 8.00 s, HELD at
    8.01 s, CLAMPING (Y2 and the pump driven) from 8.02 s: the E-stop lasted one scan."""
    _, recs = records("duration: 10\nevents:\n" + RAISE_TO_02 + "  - {t: 8.0, cmd: [estop, reset, clamp]}\n")
    after = [r for r in recs if r.t >= 8.0 - 1e-9]
    assert after[0].state == "ESTOP"
    restarted = [(round(r.t, 2), r.state) for r in after if driven(r)]
    assert restarted == [], f"driven after an E-stop pressed with reset and clamp: {restarted[:3]}"


# --- 3. an E-stop event in the scan of another command waits behind it -----------------------------------------

@pytest.mark.parametrize(("dt", "first", "estop_at"), [
    (0.01, "  - {t: 5.0, cmd: [clamp, release, stop]}\n", 5.0),  # same time, listed after three commands
    (0.01, "  - {t: 5.0, cmd: raise}\n", 5.0),  # same time, listed after the raise being held
    (0.1, "  - {t: 4.95, cmd: lower}\n", 5.0),  # the coarsest scan: 50 ms apart, one scan
    (0.01, "  - {t: 7.0, cmd: stop}\n", 7.0),  # at the scenario's last scan: the E-stop is never issued
])
def test_an_estop_command_acts_in_the_first_scan_at_or_after_it(dt: float, first: str, estop_at: float) -> None:
    """The E-stop overrides everything (ISO 13850). An ``estop`` command event that falls in the same scan as an
    earlier ``cmd`` event is queued behind it: raising at 0.102 m, ``{t: 5.0, cmd: [clamp, release, stop]}`` then
    ``{t: 5.0, cmd: estop}``: Y2 and the pump stay driven at 5.00, 5.01 and 5.02 s, ESTOP only at 5.03 s; with
    ``dt: 0.1``, a lower at 4.95 s and an E-stop at 5.0 s, both read in the scan at 5.0 s: Y2 and the pump driven
    at 5.0 s (the lower, refused against the held raise, stopped the raise), ESTOP only at 5.1 s. The product's
    own invariant 4 then breaks and lift-scenario exits 1. At the last scan (``{t: 7.0, cmd: stop}`` then
    ``{t: 7.0, cmd: estop}`` with ``duration: 7``) the queued E-stop is dropped without a word."""
    _, recs = records(f"duration: 7\ndt: {dt}\nevents:\n  - {{t: 0.5, cmd: clamp}}\n  - {{t: 3.0, cmd: raise}}\n"
                      + first + f"  - {{t: {estop_at}, cmd: estop}}\n")
    scan = next(r for r in recs if r.t >= estop_at - 1e-9)
    assert scan.state == "ESTOP" and not driven(scan), \
        f"at {scan.t:.2f} s, the scan of the E-stop: {scan.state}, y1={scan.y1} y2={scan.y2} pump={scan.pump}"


def test_lift_scenario_exits_0_on_an_estop_listed_after_a_command(tmp_path: Path) -> None:
    """The same file through the CLI: exit 1, 'invariant 4 E-stop ... at t = 5.000 s' (the runner's own delay)."""
    code, _, err = cli(tmp_path, "duration: 6\nevents:\n  - {t: 0.5, cmd: clamp}\n  - {t: 3.0, cmd: raise}\n"
                                 "  - {t: 5.0, cmd: raise}\n  - {t: 5.0, cmd: estop}\n")
    assert code == 0, err


@pytest.mark.parametrize(("dt", "pressed", "released"), [(0.1, 5.02, 5.07), (0.01, 5.001, 5.004)])
def test_an_estop_press_between_two_scans_is_not_lost(dt: float, pressed: float, released: float) -> None:
    """An E-stop button latches (ISO 13850): once pressed, the stop must act. With ``dt: 0.1``, raising, the button
    pressed at 5.02 s and released at 5.07 s: both events are read in the scan at 5.1 s, the last one wins, and the
    press is lost: RAISING on, the load raised to 0.204 m by 7 s, exit 0 (the invariants do not see the press
    either: they are given the runner's E-stop state)."""
    _, recs = records(f"duration: 7\ndt: {dt}\nevents:\n  - {{t: 0.5, cmd: clamp}}\n  - {{t: 3.0, cmd: raise}}\n"
                      f"  - {{t: {pressed}, estop: true}}\n  - {{t: {released}, estop: false}}\n")
    after = [r for r in recs if r.t >= pressed - 1e-9]
    assert after[0].state == "RAISING" or after[1].state == "ESTOP", "the scenario starts raising later"
    assert any(r.state == "ESTOP" for r in after), \
        f"E-stop pressed {pressed}-{released} s never acted: {after[-1].state}, load {after[-1].position_m:.3f} m"


# --- 4. a leak the pump makes up for: its detection is the stop that loses the hold at height -------------------

#: Findings 5 and 6 of the attack on issue 27, fixed on lift-27c: a clamp-pressure fault found with the load up while
#: Y2 feeds latches FAULT_HOLD (Y2 and the pump kept, only lowering home), and a reset is refused while the hold is
#: lost with the load off home (tests/lift_hydraulics/test_lift_hold_fault.py has the rest).


@pytest.mark.parametrize("ratio", [0.72, 0.8, 0.9, 0.928])
def test_a_leak_found_while_fed_does_not_lose_the_hold_at_height(ratio: float) -> None:
    """clamp_leak at 0.102 m, ratio 0.9 (inside its declared range): the pump holds the clamps at 3.15 MPa, above
    the 2.44 MPa the load needs. The fed-pressure monitor latches FAULT 2.99 s later; FAULT switches the pump off,
    the locked leak empties the chambers, and 1.58 s after the fault the clamp force is below the load's weight
    with the load up (at the parking height of 0.306 m the same: FAULT at 12.99 s, hold lost from 14.57 s, 0.82 MPa
    at 20 s). The monitor's own reaction exposes the hazard it found: the stop the issue said
    must not expose the leak. Fed, the clamps would have held; a safe reaction keeps Y2 feeding (or lowers) until
    the load is home."""
    p, recs = records(f"duration: 12\nparams: {{clamp_leak_pressure_ratio: {ratio}}}\nevents:\n"
                      "  - {t: 0.5, cmd: clamp}\n  - {t: 3.0, cmd: raise}\n  - {t: 5.0, cmd: stop}\n"
                      "  - {t: 5.0, fault: clamp_leak, active: true}\n")
    assert ratio * p.clamp_supply_pressure_pa > p.clamp_hold_pressure_pa  # fed, this leak still holds the load
    bad = unheld_up(recs, p)
    first_fault = next((round(r.t, 2), r.monitor) for r in recs if r.fault)
    assert bad == [], f"fault {first_fault}, then the hold lost at height from {bad[0]} ({len(bad)} scans)"


# --- 4b. a reset clears the report of a hold that is still lost at height -----------------------------------------

def test_a_reset_does_not_clear_a_hold_lost_at_height() -> None:
    """E-stop at 0.102 m, a seal leak 0.5 s later: the hold margin is reported 1.33 s after the leak (2.683 MPa) and
    the hold is gone 0.48 s later (2.437 MPa, below the 2.439 MPa the load needs). The reset at 9.0 s is accepted:
    HELD, no fault, only the WARN-level warning, with the load 0.102 m up on 1.92 MPa (parked at 0.306 m: leak at
    10.0 s, reset at 13.0 s, the same). A fault whose cause is present (the
    load up, unheld) must not be cleared by a reset (the channel errors already work that way)."""
    p, recs = records("duration: 9.5\nevents:\n  - {t: 0.5, cmd: clamp}\n  - {t: 3.0, cmd: raise}\n"
                      "  - {t: 5.0, cmd: stop}\n  - {t: 5.5, estop: true}\n  - {t: 6.0, fault: clamp_leak, active: true}\n"
                      "  - {t: 6.5, estop: false}\n  - {t: 9.0, cmd: reset}\n")
    need = p.load_kg * G
    unheld = [r for r in recs if r.position_m > p.release_safe_height_m and force_n(r, p) < need]
    silent = [(round(r.t, 2), r.state, round(r.clamp_pressure_pa / 1e6, 3)) for r in unheld if r.fault is None]
    assert unheld, "the scenario no longer loses the hold"
    assert silent == [], f"the hold lost {recs[-1].position_m:.3f} m up with no fault reported: {silent[0]} ..."


# --- 5. hostile input: exit 3 (an internal error), or accepted silently ------------------------------------------

HUGE = "1" + "0" * 400  # a YAML int too large for a float


@pytest.mark.parametrize("content", [
    f"duration: {HUGE}\n",
    f"duration: 5\nevents:\n  - {{t: {HUGE}, cmd: clamp}}\n",
    f"duration: 5\nload_kg: {HUGE}\n",
    f"duration: 5\nparams: {{load_kg: {HUGE}}}\n",
    f"duration: 5\nparams: {{clamp_count: {HUGE}}}\n",
    "<<: {duration: 5}\n",  # KeyError: 'duration'
    "<<: {events: [{t: 1, cmd: clamp}]}\nduration: 5\n",  # StopIteration
])
def test_hostile_numbers_and_merge_keys_are_refused_in_one_line(tmp_path: Path, content: str) -> None:
    """Each of these exits 3, 'internal error (a bug, please report it): OverflowError: int too large to convert
    to float' (or KeyError, StopIteration): a malformed file must be exit 2 naming the line (the README: 2 on a
    malformed scenario; 3 is a bug)."""
    code, _, err = cli(tmp_path, content)
    assert code == 2 and err.startswith("lift-scenario: error: "), (code, err)


def test_a_huge_integer_in_a_params_file_is_refused_in_one_line(tmp_path: Path) -> None:
    params = tmp_path / "params.yaml"
    params.write_text(f"lift_node:\n  ros__parameters:\n    load_kg: {HUGE}\n")
    code, _, err = cli(tmp_path, "duration: 1\n", "--params-file", str(params))
    assert code == 2 and err.startswith("lift-scenario: error: "), (code, err)


@pytest.mark.parametrize("content", [
    "<<: {duration: 3600}\nduration: 5\n",  # the key given twice, once through a merge: 5 s run, exit 0
    "duration: 5\nevents: [{t: 1, cmd: clamp}]\n<<: {events: [{t: 0.1, cmd: estop}]}\n",  # the E-stop dropped
    "duration: 5\nload_kg: 100\nparams: {load_kg: 200}\n",  # the same parameter twice, two values: 100 kg, exit 0
    "duration: 5\ndt: 0.01\nparams: {scan_dt_s: 0.05}\n",  # likewise the scan: 0.01 s, exit 0
])
def test_a_value_given_twice_is_refused(tmp_path: Path, content: str) -> None:
    """Issue 27: duplicate keys refused, anywhere. A merge key that an explicit key overrides, or a parameter
    given both at the top and in ``params``, runs with one of the two values, silently, exit 0 (the merged
    ``events`` with its E-stop is dropped without a word)."""
    code, _, err = cli(tmp_path, content)
    assert code == 2, (code, err)


@pytest.mark.parametrize("section", [
    "    load_kg: {value: 3000}\n",  # a known parameter given a mapping: dropped, 250 kg
    "    lfit: {load_kg: 3000}\n",  # a misspelt group: dropped
    "    load_kg.x: 3000\n",  # a dotted name no group has: dropped
])
def test_a_params_file_entry_the_lift_cannot_use_is_refused(tmp_path: Path, section: str) -> None:
    """``--params-file`` keeps only the undotted names of the lift_node section: a nested or dotted entry is
    dropped without a word and the run goes on at the defaults (exit 0). 'hostile input accepted silently'."""
    params = tmp_path / "params.yaml"
    params.write_text("lift_node:\n  ros__parameters:\n" + section)
    code, _, err = cli(tmp_path, "duration: 1\n", "--params-file", str(params))
    assert code == 2 and err.startswith("lift-scenario: error: "), (code, err)


# --- 6. lift-verify on hostile JSON: a traceback ------------------------------------------------------------------

@pytest.mark.parametrize("rows", [
    '[{"config": "default", "faults": []}]',  # KeyError: 'states' from verification.figures_markdown
    '[{"config": 1, "faults": 5}]',  # TypeError: 'int' object is not iterable
])
def test_lift_verify_figures_refuses_malformed_rows_in_one_line(tmp_path: Path, rows: str) -> None:
    """``lift-verify figures FILE.json`` checks only that each row has 'config' and 'faults': any other malformed
    row escapes as a traceback (exit 1 from the interpreter, which the CLI documents as an invariant broken)."""
    from lift_hydraulics import cli_verify

    path = tmp_path / "rows.json"
    path.write_text(rows)
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = cli_verify.main(["figures", str(path)])
        except Exception as exc:  # noqa: BLE001 - what a user sees as a traceback
            pytest.fail(f"lift-verify figures raised {type(exc).__name__}: {exc}")
    assert code == 2 and err.getvalue().startswith("lift-verify: error: "), (code, err.getvalue())


# --- 7. the fault table's "worst time to detect over the declared ranges" for clamp_leak -------------------------

README = Path(__file__).resolve().parents[2] / "ros2_ws" / "src" / "lift_hydraulics" / "README.md"


def _table_worst_s(fault: str, scenario: str) -> float:
    row = next(line for line in README.read_text(encoding="utf-8").splitlines()
               if line.startswith(f"| `{fault}` | `{scenario}` |"))
    return float(row.rstrip(" |").split("|")[-1].strip().split(" s")[0])


@pytest.mark.parametrize(("duration", "dt", "params"), [
    (100, 0.1, "{clamp_leak_tau_s: 1000.0}"),  # the slowest leak of the range: found 89.8 s after it began
    (12, 0.01, "{clamp_leak_pressure_ratio: 0.928}"),  # the largest visible ratio: found 4.72 s after
])
def test_a_leak_at_an_end_of_its_range_is_found_within_the_tables_worst_time(duration: float, dt: float,
                                                                              params: str) -> None:
    """The README's fault table gives 4.17 s as clamp_leak's worst time to detect over the declared ranges. Clamped
    and fed, a leak with clamp_leak_tau_s = 1000 (inside its range, one parameter at an end, as the sweep moves
    them) is found by the fed-pressure monitor 89.8 s after it began; with clamp_leak_pressure_ratio = 0.928, 4.72 s
    (both ends together: 904.6 s). The sweep that wrote the figure did not run the leak's own parameters."""
    worst = _table_worst_s("clamp_leak", "clamp_leak")
    _, recs = records(f"duration: {duration}\ndt: {dt}\nparams: {params}\nevents:\n  - {{t: 0.5, cmd: clamp}}\n"
                      "  - {t: 5.0, fault: clamp_leak, active: true}\n")
    found = next((round(r.t - 5.0, 2) for r in recs if r.fault), None)
    assert found is not None and found <= worst, f"found {found} s after the leak; the table says {worst} s at worst"
