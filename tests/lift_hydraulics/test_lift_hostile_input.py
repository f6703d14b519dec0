"""``lift-scenario`` on hostile input: every malformed file is refused in one line with exit 2, never a traceback;
exit 1 only for a broken invariant (issue 27, item 5).

The named cases are the audit's; the fuzzing runs the CLI in-process on files Hypothesis builds (YAML of every
shape, with nasty values where numbers, maps and lists are expected, binary and non-UTF-8 bytes, deep nesting,
duplicate keys) and on a list of nasty files through a real subprocess.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from .scenario_cli import run_cli
import yaml
from hypothesis import HealthCheck, given, settings, strategies as st

import lift_hydraulics
from lift_hydraulics.interlock import Command
from lift_hydraulics.scenario import load_scenario, run

SCENARIOS = Path(lift_hydraulics.__file__).parent / "scenarios"


def _cli(path: Path, *extra: str) -> tuple[int, str, str]:
    """lift-scenario in this process (as its console script calls it): exit code, stdout, stderr."""
    return run_cli(path, *extra)


def _refused(tmp_path: Path, content: str | bytes, expect: str, *extra: str) -> str:
    path = tmp_path / "bad.yaml"
    (path.write_bytes if isinstance(content, bytes) else path.write_text)(content)
    code, _, err = _cli(path, *extra)
    assert code == 2, (code, err)
    assert err.startswith("lift-scenario: error: ") and err.count("\n") == 1 and "Traceback" not in err, err
    assert expect in err, err
    return err


@pytest.mark.parametrize(("content", "expect"), [
    ("duration: .inf\n", "field 'duration' = inf: must be a finite number"),
    ("duration: .nan\n", "field 'duration' = nan: must be a finite number"),
    ("duration: 1000000000\n", "field 'duration' = 1000000000 is out of range: must be > 0 and <= 3600 (s)"),
    ("duration: 1.0e+9\n", "field 'duration' = 1000000000.0 is out of range: must be > 0 and <= 3600 (s)"),
    ("duration: 1e9\n", "field 'duration' = '1e9' is text in YAML (write an exponent with its sign and a decimal "
                         "point, as in 1.0e+3): must be a finite number"),
    ("duration: 5\nevents:\n  - {t: .inf, cmd: clamp}\n", "line 3: event field 't' = inf: must be a finite number"),
    ("duration: 5\nevents:\n  - {t: -1, cmd: clamp}\n", "line 3: event field 't' = -1.0 is out of range"),
    ("duration: 5\ndt: 1.0e-9\n", "line 2: parameter 'scan_dt_s' = 1e-09 is out of range: must be >= 0.001"),
    ("duration: 5\nload_kg: .inf\n", "line 2: field 'load_kg' = inf: must be a finite number"),
    ("duration: 5\nevents: []\nevents:\n  - {t: 1, cmd: clamp}\n",
     "line 3: not valid YAML: key 'events' is given twice (first on line 2)"),
    ("duration: 5\nevents:\n  - {t: 1, cmd: clamp, cmd: raise}\n",
     "line 3: not valid YAML: key 'cmd' is given twice (first on line 3)"),
    ("duration: 5\nparams: {load_kg: 100, load_kg: 200}\n", "key 'load_kg' is given twice"),
    ("duration: 5\nparams: []\n", "line 2: field 'params' must be a mapping of parameter values"),
    ("duration: 5\nevents: {t: 1}\n", "line 2: field 'events' must be a list"),
    ("- duration: 5\n", "a scenario must be a mapping with 'duration' and 'events'"),
    ("", "a scenario must be a mapping with 'duration' and 'events'"),
    ("duration: 5\n---\nduration: 6\n",
     "line 2: not valid YAML: but found another document (expected a single document in the stream)"),
    ("duration: 5\nparams: {inject_faults: flat_tyre}\n", "inject_faults 'flat_tyre' is not a known fault"),
    ("[" * 5000 + "]" * 5000 + "\n", "nested too deeply to be a scenario"),
    ("duration: 5\nevents:\n  - {t: 1, fault: [overload]}\n", "line 3: event field 'fault' ['overload'] is not a known"),
    ("duration: 5\nevents:\n  - {t: 1, cmd: {raise: 1}}\n", "line 3: event field 'cmd' = {'raise': 1} is not a command"),
    ("duration: 5\nparams: {clamp_leak_pressure_ratio: 0.95}\n", "clamp_leak_pressure_ratio must be below 0.9286"),
])
def test_hostile_scenario_text_is_refused_in_one_line(tmp_path: Path, content: str, expect: str) -> None:
    _refused(tmp_path, content, expect)


def test_a_file_that_is_not_utf8_is_refused_in_one_line(tmp_path: Path) -> None:
    _refused(tmp_path, b"duration: 5\n# caf\xe9\n", "cannot read scenario")
    err = _refused(tmp_path, b"\xff\xfe\x00binary\x00\x9c", "not UTF-8 text (byte 0xff at offset 0)")
    assert "bad.yaml" in err
    _refused(tmp_path, b"duration: 5\x00\x01\n", "not valid YAML")  # UTF-8, but control characters


def test_a_params_file_that_is_hostile_is_refused_in_one_line(tmp_path: Path) -> None:
    scenario = SCENARIOS / "normal_cycle.yaml"
    params = tmp_path / "params.yaml"
    params.write_bytes(b"lift_node:\n  ros__parameters:\n    load_kg: 2\xe90\n")
    code, _, err = _cli(scenario, "--params-file", str(params))
    assert code == 2 and err.count("\n") == 1 and "not UTF-8 text (byte 0xe9 at offset 44)" in err, err
    params.write_text("lift_node:\n  ros__parameters:\n    load_kg: 100.0\n    load_kg: 200.0\n")
    code, _, err = _cli(scenario, "--params-file", str(params))
    assert code == 2 and err.count("\n") == 1 and "key 'load_kg' is given twice (first on line 3)" in err, err
    params.write_text("lift_node:\n  ros__parameters:\n    stall_time_s: .inf\n")
    code, _, err = _cli(scenario, "--params-file", str(params))
    assert code == 2 and err.count("\n") == 1 and "stall_time_s" in err, err


def test_the_shipped_params_files_are_a_base_configuration(tmp_path: Path) -> None:
    """The project's params files hold every node's parameters: the lift takes its own (the /** groups and
    rclpy's are the other nodes' business), as its node does."""
    from youbot_core.sim_config import shipped_config

    for name in ("default", "cell"):
        code, out, err = _cli(SCENARIOS / "normal_cycle.yaml", "--params-file", str(shipped_config(name)))
        assert code == 0, err
        assert json.loads(out.splitlines()[-1])["state"] == "UNCLAMPED"


def test_inject_faults_in_a_scenarios_params_are_active_from_t_0(tmp_path: Path) -> None:
    """The audit's scenario: inject_faults in params was accepted and ignored. It is a fault active from t = 0,
    until an event clears it; from a params file alike."""
    path = tmp_path / "inject.yaml"
    path.write_text("duration: 3\nparams: {inject_faults: 'b2_stuck_closed'}\nevents:\n"
                    "  - {t: 2.0, fault: b2_stuck_closed, active: false}\n")
    recs = list(run(load_scenario(path)))
    assert recs[0].faults == ["b2_stuck_closed"] and recs[0].state == "FAULT"
    assert recs[0].fault == "B2 made while clamps released (switch stuck closed?)"
    assert recs[-1].faults == []
    params = tmp_path / "params.yaml"
    params.write_text("lift_node:\n  ros__parameters:\n    inject_faults: 'overload'\n")
    code, out, err = _cli(SCENARIOS / "normal_cycle.yaml", "--params-file", str(params))
    lines = [json.loads(line) for line in out.splitlines()]
    assert code == 0, err
    assert lines[0]["faults"] == ["overload"] and any(r["monitor"] == "stall" for r in lines)
    assert max(r["position_m"] for r in lines) == 0.0  # overloaded from the start: nothing rose


def test_a_command_list_obeys_the_estop_first(tmp_path: Path) -> None:
    """The audit's ``cmd: [estop, raise]`` dropped the E-stop and the raise went on. Pressed together: the
    E-stop overrides everything pressed with it (attack-27: a reset pressed with it was taken): the raise is
    dropped, never issued."""
    path = tmp_path / "list.yaml"
    path.write_text("duration: 6\nevents:\n  - {t: 0.5, cmd: clamp}\n  - {t: 3.0, cmd: raise}\n"
                    "  - {t: 4.0, cmd: [raise, estop]}\n")
    recs = list(run(load_scenario(path)))
    hit = next(r for r in recs if r.t >= 4.0 - 1e-9)
    assert hit.state == "ESTOP" and not (hit.y1 or hit.pump)
    after = [r for r in recs if r.t > 4.0]
    assert all(r.refused is None for r in after)  # the raise is not issued after the E-stop at all
    assert all(r.state == "ESTOP" and not r.y1 for r in after)
    assert max(r.position_m for r in after) - hit.position_m <= 0.0
    from lift_hydraulics.scenario import presses

    assert presses([Command.RAISE, Command.ESTOP]) == [(Command.ESTOP,)]
    assert presses([Command.LOWER, Command.STOP, Command.RAISE]) == [(Command.STOP,)]  # the stop overrides the starts
    assert presses([Command.CLAMP, Command.CLAMP]) == [(Command.CLAMP,)]


def test_exit_1_is_only_for_a_broken_invariant(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """1 names the invariant; an internal error (a bug) is 3 with one line, not 1 and not a traceback."""
    from lift_hydraulics import emulator

    def broken(*_a, **_k):
        raise ZeroDivisionError("float division by zero")

    monkeypatch.setattr(emulator.hydraulics, "step", broken)
    code, _, err = _cli(SCENARIOS / "normal_cycle.yaml")
    assert code == 3 and err == ("lift-scenario: internal error (a bug, please report it): ZeroDivisionError: float "
                                 "division by zero\n")


# --- fuzzing ----------------------------------------------------------------------------------------------
_NASTY = st.sampled_from([float("inf"), float("-inf"), float("nan"), 1e308, -1e308, 0, -1, 1e-320, 2**70, True,
                          None, "", "x" * 300, [], {}, [1, 2], {"a": 1}, "1e3", "raise", "\u00e9\u0000"])
_VALUES = st.recursive(_NASTY | st.floats(-1e3, 1e3) | st.integers(-10, 10) | st.text(max_size=8),
                       lambda inner: st.lists(inner, max_size=3) | st.dictionaries(st.text(max_size=6), inner,
                                                                                      max_size=3),
                       max_leaves=8)
_EVENT = st.dictionaries(st.sampled_from(["t", "cmd", "fault", "active", "estop", "x"]),
                         st.one_of(_VALUES, st.sampled_from(["clamp", "raise", "estop", "overload", "power_loss"]),
                                   st.lists(st.sampled_from(["raise", "lower", "estop", "stop", "reset"]),
                                            max_size=3), st.floats(0, 3)), max_size=4)
_DOC = st.fixed_dictionaries({}, optional={
    "duration": st.one_of(_VALUES, st.floats(0.01, 3.0)),
    "dt": st.one_of(_VALUES, st.sampled_from([0.001, 0.01, 0.05, 0.1])),
    "load_kg": _VALUES,
    "params": st.one_of(_VALUES, st.dictionaries(st.sampled_from(["load_kg", "stall_time_s", "inject_faults",
                                                                   "scan_dt_s", "clamp_leak_pressure_ratio", "nope"]),
                                                 _VALUES, max_size=3)),
    "events": st.one_of(_VALUES, st.lists(_EVENT, max_size=6)),
    "extra": _VALUES,
}) | _VALUES


@settings(max_examples=150, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(doc=_DOC, raw=st.binary(max_size=40), mode=st.sampled_from(["yaml", "binary", "mixed"]))
def test_fuzzed_scenario_files_never_give_a_traceback(tmp_path: Path, doc, raw: bytes, mode: str) -> None:
    """Whatever the file holds, lift-scenario exits 0 (every invariant held), 1 (one broke, named) or 2 (refused,
    in one line): never a traceback, never the internal-error exit."""
    text = yaml.safe_dump(doc, allow_unicode=True).encode("utf-8", "surrogatepass") if mode != "binary" else b""
    content = {"yaml": text, "binary": raw, "mixed": text + raw}[mode]
    path = tmp_path / "fuzz.yaml"
    path.write_bytes(content)
    code, _, err = _cli(path)
    assert code in (0, 1, 2), (code, err)
    assert "Traceback" not in err and (code == 0 or err.count("\n") == 1), err


NASTY_FILES: dict[str, bytes] = {
    "empty": b"",
    "binary": bytes(range(256)),
    "utf16": "duration: 5\n".encode("utf-16"),
    "list": b"- 1\n- 2\n",
    "scalar": b"42\n",
    "huge_numbers": b"duration: 1e400\n",
    "negative_time": b"duration: 5\nevents:\n  - {t: -0.5, cmd: clamp}\n",
    "unknown_keys": b"duration: 5\nwhatever: 1\n",
    "wrong_types": b"duration: 'five'\n",
    "deep": b"duration: " + b"[" * 20000 + b"]" * 20000 + b"\n",
    "alias_bomb": b"a: &a [1, 1, 1, 1]\nb: &b [*a, *a, *a, *a]\nc: &c [*b, *b, *b, *b]\nduration: *c\n",
    "tabs": b"duration:\t5\n\tevents: []\n",
    "bom": b"\xef\xbb\xbfduration: 1\n",
}


@pytest.mark.parametrize("name", sorted(NASTY_FILES))
def test_nasty_files_through_the_console_script(tmp_path: Path, name: str) -> None:
    path = tmp_path / f"{name}.yaml"
    path.write_bytes(NASTY_FILES[name])
    exe = Path(sys.executable).parent / "lift-scenario"
    proc = subprocess.run([str(exe), str(path)], capture_output=True, text=True, timeout=120)
    assert "Traceback" not in proc.stderr, proc.stderr
    if name == "bom":  # a UTF-8 byte-order mark is UTF-8: a valid one-second scenario
        assert proc.returncode == 0, proc.stderr
        return
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1, (proc.returncode, proc.stderr)


def test_the_longest_scenario_is_declared() -> None:
    from lift_hydraulics.scenario import MAX_DURATION_S

    assert MAX_DURATION_S == 3600.0
