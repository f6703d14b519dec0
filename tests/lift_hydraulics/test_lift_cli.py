"""The lift's command lines as a user runs them (issue 32): real subprocesses of the console scripts.

* ``lift-verify explore/detection --json PATH`` checks PATH before any exploration runs: a directory, a missing
  folder or an unwritable one is one line and exit 2, and nothing is explored;
* ``lift-verify`` is on the shared parser (a value may start with a minus) and states its exit codes in --help;
* ``lift-scenario --params-file`` takes any shipped config, and a run's params.yaml (which has every node's
  sections and the launcher's parameters), reading the lift's section of it.
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
from pathlib import Path

import pytest
import yaml

import lift_hydraulics
from lift_hydraulics import detection_sweep

SCENARIOS = Path(lift_hydraulics.__file__).parent / "scenarios"
NORMAL = SCENARIOS / "normal_cycle.yaml"
PACKAGE = Path(lift_hydraulics.__file__).parent.parent  # the package directory (results/, in a source checkout)


def _tool(name: str) -> str:
    path = shutil.which(name) or str(Path(os.sys.executable).parent / name)
    assert Path(path).exists(), name
    return path


def _run(*args: str, timeout: float = 120.0) -> subprocess.CompletedProcess:
    """The console script in a session of its own: on a timeout its whole group (the sweep's pool workers, forked)
    is killed, not only the script."""
    proc = subprocess.Popen([_tool(args[0]), *args[1:]], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)
    try:
        out, err = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate()
        raise
    return subprocess.CompletedProcess(proc.args, proc.returncode, out, err)


@pytest.mark.parametrize("what", ["explore", "detection"])
@pytest.mark.parametrize("target", ["directory", "missing folder", "file in a file"])
def test_a_json_path_that_cannot_be_written_is_refused_before_any_work(tmp_path: Path, what: str,
                                                                       target: str) -> None:
    blocker = tmp_path / "plain.txt"
    blocker.write_text("x")
    path = {"directory": tmp_path, "missing folder": tmp_path / "nowhere" / "out.json",
            "file in a file": blocker / "out.json"}[target]
    r = _run("lift-verify", what, "--json", str(path))
    assert r.returncode == 2, (r.returncode, r.stdout, r.stderr)
    assert r.stderr.count("\n") == 1 and r.stderr.startswith("lift-verify: error: --json "), r.stderr
    assert "Traceback" not in r.stderr
    assert r.stdout == ""  # nothing was explored (an exploration prints a line as each one finishes)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["plain.txt"]


def test_a_writable_json_path_is_taken(tmp_path: Path) -> None:
    """The check lets a good path through: a bounded exploration (no fault, no events) writes it."""
    out = tmp_path / "x.json"
    r = _run("lift-verify", "explore", "--faults", "none", "--events", "none", "--json", str(out))
    assert r.returncode == 0, r.stderr
    rows = json.loads(out.read_text())
    assert [row["faults"] for row in rows] == [[]] and rows[0]["violation"] is None


def test_lift_verify_help_states_its_exit_codes_and_takes_a_minus_value(tmp_path: Path) -> None:
    r = _run("lift-verify", "--help")
    assert r.returncode == 0
    assert "Exit codes: 0 when" in r.stdout and "2 on bad arguments" in r.stdout and "130" in r.stdout
    # the shared parser reads "-0.5" as a value (plain argparse on 3.11 would say "expected one argument")
    r = _run("lift-verify", "explore", "--quantum", "-0.5")
    assert r.returncode == 2 and r.stderr.strip() == \
        "lift-verify: error: --quantum -0.5 is out of range: must be > 0 and <= 0.1", r.stderr
    r = _run("lift-verify", "explore", "--jobs", "-1")
    assert r.returncode == 2 and "--jobs -1 is out of range" in r.stderr


def test_a_detection_file_that_is_not_one_is_refused_in_one_line(tmp_path: Path) -> None:
    for text in ('{"not": "rows"}', '[{"config": "x"}]', "[1, 2]", "not json"):
        path = tmp_path / "d.json"
        path.write_text(text)
        r = _run("lift-verify", "table", "--detection", str(path))
        assert r.returncode == 2 and r.stderr.count("\n") == 1 and "Traceback" not in r.stderr, (text, r.stderr)
    r = _run("lift-verify", "table", "--detection", str(tmp_path))
    assert r.returncode == 2 and r.stderr.count("\n") == 1, r.stderr


def _shipped() -> list[Path]:
    import youbot_core

    return sorted((Path(youbot_core.__file__).parent / "config").glob("*.yaml"))


@pytest.mark.parametrize("config", [p.name for p in _shipped()])
def test_lift_scenario_takes_every_shipped_config_as_its_base(tmp_path: Path, config: str) -> None:
    path = next(p for p in _shipped() if p.name == config)
    r = _run("lift-scenario", str(NORMAL), "--params-file", str(path))
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout.splitlines()[-1])["state"] == "UNCLAMPED"


def test_lift_scenario_reads_the_lift_section_of_a_runs_params_file(tmp_path: Path) -> None:
    """A run's params.yaml (the launcher's write_params: every node's section with the launch parameters added)
    is a base configuration; the lift's own section is what counts (its scan time shows in the records)."""
    from youbot_bringup.graph import LOCKSTEP, graph_specs
    from youbot_bringup.launcher import write_params
    from youbot_core.sim_config import shipped_config

    config = tmp_path / "cell.yaml"
    doc = yaml.safe_load(shipped_config("cell").read_text())
    doc["lift_node"]["ros__parameters"]["scan_dt_s"] = 0.02
    config.write_text(yaml.safe_dump(doc, sort_keys=False))
    run_dir = tmp_path / "run"
    run_dir.mkdir()
    params = write_params(config, run_dir, k=None, mode=LOCKSTEP, result_file=run_dir / "result.json",
                          nodes=graph_specs(cell=True))
    written = yaml.safe_load(params.read_text())
    assert len(written) > 3 and "use_sim_time" in written["lift_node"]["ros__parameters"]  # other sections, too
    scenario = tmp_path / "cycle.yaml"  # the normal cycle, with no scan time of its own
    scenario.write_text("\n".join(line for line in NORMAL.read_text().splitlines() if not line.startswith("dt:")))
    r = _run("lift-scenario", str(scenario), "--params-file", str(params))
    assert r.returncode == 0, r.stderr
    records = [json.loads(line) for line in r.stdout.splitlines()]
    assert round(records[1]["t"] - records[0]["t"], 9) == 0.02
    assert records[-1]["state"] == "UNCLAMPED"


@pytest.mark.parametrize("part", ["0/2", "3/2", "x", "1/0", "1/2/3"])
def test_a_bad_detection_part_is_refused_in_one_line(part: str) -> None:
    r = _run("lift-verify", "detection", "--part", part)
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and "--part" in r.stderr and r.stdout == "", r.stderr


def test_resume_needs_a_detection_file_and_refuses_one_that_is_not(tmp_path: Path) -> None:
    r = _run("lift-verify", "detection", "--resume")
    assert r.returncode == 2 and r.stderr.strip() == "lift-verify: error: --resume needs --json (the file to go on with)"
    path = tmp_path / "d.json"
    path.write_text('{"not": "rows"}')
    r = _run("lift-verify", "detection", "--resume", "--json", str(path))
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and "Traceback" not in r.stderr, r.stderr
    assert r.stdout == "" and path.read_text() == '{"not": "rows"}'  # nothing run, the file untouched


def test_a_resumed_detection_runs_only_what_the_shipped_code_has_not_measured(tmp_path: Path) -> None:
    """A recorded half with one row made stale (another code's fingerprint) and one removed: --resume keeps the
    rest, measures those two again, and the file ends equal to the recording (the measurement is deterministic)."""
    recorded = json.loads((PACKAGE / "results" / "detection_1of2.json").read_text())
    code = detection_sweep.fingerprint()  # stale, the resume would measure the whole half again (an hour's work)
    assert {row["code"] for row in recorded} == {code}, "results/detection_1of2.json is stale: record it again"
    defaults = [i for i, row in enumerate(recorded) if row["config"] == "defaults"]  # the cheapest runs
    doctored = [dict(row) for row in recorded]
    doctored[defaults[0]]["code"] = "0000000000000000"
    doctored[defaults[0]]["worst_s"] = 99.0
    del doctored[defaults[1]]
    path = tmp_path / "d.json"
    path.write_text(json.dumps(doctored))
    r = _run("lift-verify", "detection", "--part", "1/2", "--resume", "--json", str(path), timeout=300)
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith(f"resumed: {len(recorded) - 2} runs kept from {path}, 2 left to run\n"), r.stdout
    assert json.loads(path.read_text()) == recorded
