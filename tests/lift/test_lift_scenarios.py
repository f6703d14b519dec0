"""One test per shipped scenario, asserting the outcome its comment states; the lift-scenario and design-report CLIs."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

import lift_hydraulics
from lift_hydraulics import cli_design, cli_scenario
from lift_hydraulics.emulator import ScanRecord
from lift_hydraulics.errors import ScenarioError
from lift_hydraulics.lift_params import LiftParams
from lift_hydraulics.scenario import load_scenario, parse_scenario, run

SCENARIOS = Path(lift_hydraulics.__file__).parent / "scenarios"
P = LiftParams()
HOME_M = P.a1_made_below_m + P.home_tolerance_s * P.lower_speed_m_s  # the worst "home" with A1 stuck closed


def records(name: str) -> list[ScanRecord]:
    return list(run(load_scenario(SCENARIOS / f"{name}.yaml")))


def at(recs: list[ScanRecord], t: float) -> ScanRecord:
    return min(recs, key=lambda r: abs(r.t - t))


def refusals(recs: list[ScanRecord]) -> list[str]:
    return [r.refused for r in recs if r.refused]


def first(recs: list[ScanRecord], predicate) -> ScanRecord:
    return next(r for r in recs if predicate(r))


def assert_clamps_released_only_at_home(recs: list[ScanRecord]) -> None:
    for a, b in zip(recs, recs[1:]):
        if a.clamped and not b.clamped:
            assert b.position_m <= HOME_M, f"clamps released at {b.position_m} m, t={b.t}"


def test_every_shipped_scenario_has_a_test() -> None:
    shipped = {p.stem for p in SCENARIOS.glob("*.yaml")}
    tested = {name.removeprefix("test_scenario_") for name in globals() if name.startswith("test_scenario_")}
    assert shipped == tested
    for path in SCENARIOS.glob("*.yaml"):
        assert "Expected:" in path.read_text()


def test_scenario_normal_cycle() -> None:
    recs = records("normal_cycle")
    assert first(recs, lambda r: r.state == "CLAMPED").t < 3.0
    assert max(r.position_m for r in recs) == pytest.approx(0.36, abs=0.01)
    assert recs[-1].state == "UNCLAMPED" and recs[-1].a1 and not recs[-1].clamped
    assert refusals(recs) == [] and all(r.fault is None for r in recs)
    assert_clamps_released_only_at_home(recs)


def test_scenario_supply_pressure_loss() -> None:
    recs = records("supply_pressure_loss")
    held = [r for r in recs if 6.0 < r.t < 22.0]
    assert max(r.position_m for r in held) - min(r.position_m for r in held) < 16.0 * P.check_valve_drift_m_s + 1e-9
    assert all(r.clamped for r in held)
    fault = first(recs, lambda r: r.state == "FAULT")
    assert fault.fault == "lower watchdog: home not reached within 11.0 s"
    assert fault.t == pytest.approx(9.0 + 1.5 * P.nominal_lower_s, abs=0.02)
    assert recs[-1].state == "UNCLAMPED" and recs[-1].a1
    assert_clamps_released_only_at_home(recs)


def test_scenario_b2_chatter() -> None:
    recs = records("b2_chatter")
    fault = first(recs, lambda r: r.state == "FAULT")
    assert fault.t == pytest.approx(4.0) and fault.fault == "B2 lost while raising" and not fault.y1
    assert at(recs, 6.0).refused == "raise refused: clamps not confirmed (B2 open)"
    assert not any(r.y1 or r.yn1 for r in recs if 4.0 <= r.t < 7.0)
    assert recs[-1].state == "UNCLAMPED" and recs[-1].a1
    assert_clamps_released_only_at_home(recs)


def test_scenario_b2_stuck_open() -> None:
    recs = records("b2_stuck_open")
    assert at(recs, 3.0).refused == "raise refused: clamps not confirmed (B2 open)"
    assert at(recs, 4.9).state == "CLAMPING" and at(recs, 4.9).clamped
    assert max(r.position_m for r in recs) == 0.0
    assert recs[-1].state == "UNCLAMPED"


def test_scenario_b2_stuck_closed() -> None:
    recs = records("b2_stuck_closed")
    assert at(recs, 0.5).refused == "clamp refused: B2 made while clamps released (switch stuck closed?)"
    assert not any(r.y1 or r.yn1 or r.y2 or r.clamped for r in recs)
    assert at(recs, 3.0).refused == "raise refused: clamps not confirmed (clamps released)"


def test_scenario_a1_stuck_closed() -> None:
    recs = records("a1_stuck_closed")
    fault = first(recs, lambda r: r.state == "FAULT")
    assert fault.t == pytest.approx(4.0) and fault.fault == "raise watchdog: A1 still made 1.0 s after raise started"
    assert at(recs, 7.0).refused == "release refused: lift not at home (A1 made but 0.75 s of lowering expected)"
    assert recs[-1].state == "UNCLAMPED" and recs[-1].position_m <= HOME_M
    assert_clamps_released_only_at_home(recs)


def test_scenario_a1_stuck_open() -> None:
    recs = records("a1_stuck_open")
    fault = first(recs, lambda r: r.state == "FAULT")
    assert fault.fault == "lower watchdog: home not reached within 11.0 s"
    assert fault.t == pytest.approx(7.0 + 1.5 * P.nominal_lower_s, abs=0.02)
    assert at(recs, 21.0).refused == "release refused: lift not at home (A1 open)"
    assert all(r.clamped for r in recs if r.t > 3.0)


def test_scenario_power_loss() -> None:
    recs = records("power_loss")
    off = [r for r in recs if r.state == "POWER_OFF"]
    assert off[0].t == pytest.approx(5.0) and all(not (r.y1 or r.yn1 or r.y2) for r in off)
    assert all(r.clamped for r in off)
    assert off[-1].position_m == pytest.approx(off[0].position_m, abs=3.0 * P.check_valve_drift_m_s + 1e-9)
    back = at(recs, 8.0)
    assert back.state == "POWER_RESTORED" and back.y2 and not back.y1
    assert at(recs, 9.0).refused == "raise refused: power returned; reset required"
    assert recs[-1].state == "UNCLAMPED" and recs[-1].a1
    assert_clamps_released_only_at_home(recs)


def test_scenario_overload() -> None:
    recs = records("overload")
    stalled = [r for r in recs if 3.05 < r.t < 4.0]
    assert all(r.lift_pressure_pa == P.relief_pressure_pa and r.position_m == 0.0 for r in stalled)
    fault = first(recs, lambda r: r.state == "FAULT")
    assert fault.t == pytest.approx(4.0) and fault.fault.startswith("raise watchdog")
    assert at(recs, 7.0).refused.startswith("release refused: lift not at home (A1 made but")
    assert recs[-1].state == "UNCLAMPED"


def test_scenario_clamp_leak() -> None:
    recs = records("clamp_leak")
    fault = first(recs, lambda r: r.state == "FAULT")
    assert 5.0 < fault.t < 5.2 and fault.fault == "B2 lost while raising" and not fault.y1
    assert at(recs, 7.0).refused == "lower refused: clamps not confirmed (B2 open)"
    assert at(recs, 8.5).clamp_pressure_pa == pytest.approx(1.75e6, rel=0.01) and at(recs, 8.5).clamped
    assert recs[-1].state == "UNCLAMPED" and recs[-1].a1
    assert_clamps_released_only_at_home(recs)


def test_scenario_estop() -> None:
    recs = records("estop")
    hit = at(recs, 5.0)
    assert hit.state == "ESTOP" and not hit.y1 and hit.y2
    assert at(recs, 6.0).refused == "reset refused: E-stop still pressed"
    assert not any(r.y1 or r.yn1 for r in recs if 5.0 <= r.t < 10.0)
    assert recs[-1].state == "UNCLAMPED" and recs[-1].a1
    assert_clamps_released_only_at_home(recs)


def test_lift_scenario_cli_prints_one_json_object_per_scan() -> None:
    result = subprocess.run([sys.executable, "-m", "lift_hydraulics.cli_scenario", str(SCENARIOS / "normal_cycle.yaml")],
                            capture_output=True, text=True, check=True)
    lines = [json.loads(line) for line in result.stdout.splitlines()]
    assert len(lines) == 2301  # 23 s at 10 ms, both ends included
    assert set(lines[0]) == {"t", "state", "y1", "yn1", "y2", "b2", "a1", "clamped", "position_m", "clamp_pressure_pa",
                             "lift_pressure_pa", "estop", "faults", "refused"}
    assert lines[-1]["state"] == "UNCLAMPED" and lines[-1]["t"] == 23.0


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("duration: 5\nevents:\n  - {t: 1.0, cmd: jump}\n",
         "line 3: event field 'cmd' = 'jump' is not a command: must be one of clamp, release, raise, lower, stop, "
         "estop, reset"),
        ("duration: 5\nevents:\n  - {t: 1.0, cmd: clamp}\n  - {t: 9.0, cmd: raise}\n",
         "line 4: event field 't' = 9.0 is out of range: must be within [0, duration=5.0]"),
        ("duration: 5\nevents:\n  - {t: 1.0, fault: flat_tyre}\n",
         "line 3: event field 'fault' 'flat_tyre' is not a known fault: must be one of supply_pressure_loss"),
        ("duration: -1\n", "line 1: field 'duration' = -1 is out of range: must be > 0"),
        ("duration: 5\nspeed: 3\n", "line 2: unknown field 'speed': allowed fields are duration, dt, load_kg"),
        ("duration: 5\ndt: 0.5\n", "line 2: parameter 'scan_dt_s' = 0.5 is out of range: must be > 0.0 and <= 0.1"),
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
                   "design input was 23 kN"):
        assert needle in out, needle
    assert out.splitlines()[0].split()[:4] == ["quantity", "inputs", "formula", "result"]
