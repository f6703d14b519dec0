"""Every CLI as a user meets it (issue 32 item 7): each case of the issue, a real subprocess each.

- All tools on the shared parser: ``--help`` ends with the exit codes, a usage error is one line, exit 2.
- Output paths are checked before any work (``youbot-launch --out <a file>`` was a traceback).
- A key given twice in a params file is refused, naming its lines.
- ``youbot-replay --as bogus`` is refused before the bag is read; ``--tol -1e-9`` is a value.
- ``youbot-sim``: one scene-6 row per 0.01 s at k = 2 (2,120 rows on the default task); ``--kp 0`` says
  "never settled"; the gain check is silent for Ki = 0.3, which settles with the shipped clamp, and warns
  for ``--ki 1e6`` and ``--kp 250``, which never settle.
- Far-fetched tasks get a line before the run: a cube pose in centimetres (sim time, file size), and a
  workcell whose ``cell.max_run_s`` is shorter than its plan and lift need.

The youbot-sim runs are one module fixture, shared by the assertions. A truncated bag's replay is in
tests/youbot_bringup/test_replay_short_run.py (it needs a recorded run).
"""

from __future__ import annotations

import json
import signal
import subprocess
from pathlib import Path

import numpy as np
import pytest
import yaml

from youbot_core.sim_config import shipped_config

from .conftest import env, run, tool

#: The tools of the robot's side (the lift's and youbot-bag-play have their own owners and tests).
TOOLS = ("youbot-sim", "youbot-tune", "youbot-capstone", "youbot-launch", "youbot-replay", "youbot-analyze",
         "youbot-physics", "youbot-bag-recover")
GAIN_WARNING = "warning: Kp ="


def one_line(ran, prog: str) -> str:
    """The single line of a refusal: exit 2, nothing on stdout, one line on stderr, no traceback."""
    assert ran.code == 2, (ran.code, ran.stdout, ran.stderr)
    assert "Traceback" not in ran.stderr and ran.stderr.count("\n") == 1, ran.stderr
    assert ran.stderr.startswith(f"{prog}: error: "), ran.stderr
    return ran.stderr.strip()


@pytest.mark.parametrize("prog", TOOLS)
def test_help_states_the_exit_codes_and_a_usage_error_is_one_line(prog, tmp_path):
    helped = run(prog, "--help", cwd=tmp_path)
    assert helped.code == 0, helped.stderr
    codes = helped.stdout.split("\nexit codes:\n")[1].splitlines()
    assert [line.split()[0] for line in codes if line.strip()][:1] == ["0"]
    assert any(line.split()[0] == "2" for line in codes if line.strip()), helped.stdout
    bad = run(prog, "--no-such-option", cwd=tmp_path)
    assert one_line(bad, prog).endswith(f"(see {prog} --help)")


@pytest.fixture
def a_file(tmp_path) -> Path:
    path = tmp_path / "taken"
    path.write_text("a file, not a directory\n", encoding="utf-8")
    return path


@pytest.mark.parametrize("prog, args", [
    ("youbot-launch", ()), ("youbot-sim", ()), ("youbot-tune", ()), ("youbot-capstone", ()),
    ("youbot-analyze", ("no_such.mcap",)), ("youbot-replay", ("no_such.mcap", "--node", "controller_node")),
    ("youbot-physics", ("no_such_run",)),
])
def test_an_out_that_is_a_file_is_refused_before_any_work(prog, args, a_file, tmp_path):
    ran = run(prog, *args, "--out", str(a_file), cwd=tmp_path)
    assert one_line(ran, prog) == f"{prog}: error: --out {str(a_file)!r} exists and is not a directory"
    under = run(prog, *args, "--out", str(a_file / "run"), cwd=tmp_path)
    assert f"{str(a_file)!r} is a file, not a directory" in one_line(under, prog)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["taken"]  # nothing written


def duplicate_key_config(tmp_path: Path) -> Path:
    text = shipped_config("default").read_text(encoding="utf-8")
    assert "\n      kp: " in text  # the shipped file's control group
    path = tmp_path / "twice.yaml"
    path.write_text(text.replace("\n      kp: ", "\n      kp: 5.0\n      kp: ", 1), encoding="utf-8")
    return path


@pytest.mark.parametrize("prog", ["youbot-sim", "youbot-launch", "youbot-tune"])
def test_a_key_given_twice_is_refused_naming_its_lines(prog, tmp_path):
    config = duplicate_key_config(tmp_path)
    second = next(i for i, line in enumerate(config.read_text().splitlines(), 1) if line.startswith("      kp: 5.0")) + 1
    ran = run(prog, "--config", str(config), "--out", str(tmp_path / "out"), cwd=tmp_path)
    line = one_line(ran, prog)
    assert f"at line {second}: key 'kp' is given twice (first on line {second - 1})" in line, line


def test_replay_refuses_a_bogus_as_before_reading_the_bag(tmp_path):
    mine = tmp_path / "my_node.py"
    mine.write_text("print('never run')\n", encoding="utf-8")
    missing = str(tmp_path / "no_such.mcap")  # the bag is not even there: --as is refused first
    ran = run("youbot-replay", missing, "--node", str(mine), "--as", "bogus", "--out", "o", cwd=tmp_path)
    assert "--as 'bogus' is not a node of the recorded graph" in one_line(ran, "youbot-replay")
    ran = run("youbot-replay", missing, "--node", "controller_node", "--as", "bogus", "--out", "o", cwd=tmp_path)
    assert "--as is for an executable path" in one_line(ran, "youbot-replay")


def test_replay_takes_a_negative_tol_as_a_value_and_refuses_it_by_its_range(tmp_path):
    ran = run("youbot-replay", "no_such.mcap", "--node", "controller_node", "--tol", "-1e-9", "--out", "o",
              cwd=tmp_path)
    assert "--tol must be a finite number >= 0, got -1e-09" in one_line(ran, "youbot-replay")


# --- youbot-sim on the default task ---------------------------------------------------------------
RUNS = {"k2": ("--k", "2"), "ki0.3": ("--ki", "0.3"), "ki1e6": ("--ki", "1e6"), "kp250": ("--kp", "250"),
        "kp0": ("--kp", "0")}


@pytest.fixture(scope="module")
def sims(tmp_path_factory) -> dict:
    cwd = tmp_path_factory.mktemp("sims")
    return {name: (run("youbot-sim", *args, "--out", name, "--quiet", cwd=cwd), cwd / name)
            for name, args in RUNS.items()}


def summary_of(out: Path) -> dict:
    return json.loads((out / "summary.json").read_text(encoding="utf-8"))


def test_k2_writes_one_scene6_row_per_0_01_s(sims):
    ran, out = sims["k2"]
    assert ran.code == 0, ran.stderr
    s = summary_of(out)
    assert s["steps"] == 4238 and s["dt_s"] == 0.005  # the servo ran at 200 Hz ...
    scene6 = np.loadtxt(out / "youbot_scene6.csv", delimiter=",")
    assert scene6.shape == (2120, 13)  # ... and scene 6 plays 21.19 s at 0.01 s a row
    assert np.loadtxt(out / "reference_scene8.csv", delimiter=",").shape == (2120, 13)
    xerr = np.loadtxt(out / "xerr.csv", delimiter=",")
    ticks = np.loadtxt(out / "xerr_ticks.csv", delimiter=",", skiprows=1)
    assert xerr.shape == (2119, 6) and ticks.shape == (4238, 7)
    np.testing.assert_array_equal(ticks[::2, 1:], xerr)


def test_kp_0_says_never_settled(sims):
    ran, out = sims["kp0"]
    assert ran.code == 1 and summary_of(out)["settling_time_s"] is None
    assert "never settled" in ran.stdout and "None" not in ran.stdout, ran.stdout
    assert "no proportional gain" in ran.stderr


def test_the_gain_check_is_silent_for_ki_0_3_which_settles_with_the_clamp(sims):
    ran, out = sims["ki0.3"]
    assert ran.code == 0 and GAIN_WARNING not in ran.stderr, ran.stderr
    s = summary_of(out)
    assert s["settling_time_s"] == 2.06 <= s["segment_starts_s"][1]  # the README's figure (Ki = 0: 2.18 s)


@pytest.mark.parametrize("name, says", [("ki1e6", "Ki·dt² = 100 ≥ 4 − 2·Kp·dt"), ("kp250", "Kp·dt = 2.5 ≥ 2")])
def test_the_gain_check_warns_for_gains_that_never_settle(sims, name, says):
    ran, out = sims[name]
    warnings = [line for line in ran.stderr.splitlines() if GAIN_WARNING in line]
    assert len(warnings) == 1 and says in warnings[0] and "unstable" in warnings[0], ran.stderr
    assert summary_of(out)["settling_time_s"] is None and "never settled" in ran.stdout


# --- far-fetched tasks ------------------------------------------------------------------------------
def test_a_cube_in_centimetres_is_warned_about_before_the_run(tmp_path):
    # 100 m away: 1,887 s of sim time and about 150 MB of CSVs (the README's figures). The line comes before the first tick;
    # the run is then stopped (Ctrl-C: one line, exit 130), not waited for.
    proc = subprocess.Popen([*tool("youbot-sim"), "--cube-initial", "100,100,0", "--out", "far", "--quiet"],
                            cwd=tmp_path, env=env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        before = []
        while not (before and "far-fetched" in before[-1]) and (line := proc.stderr.readline()):
            before.append(line)  # the gain and reach checks may speak first
        proc.send_signal(signal.SIGINT)
        _, rest_err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    line = before[-1]
    assert line.startswith("youbot-sim: warning: a far-fetched task: its reference runs "), before
    seconds = float(line.split("runs ")[1].split(" s of sim time")[0])
    assert seconds == 1887
    megabytes = float(line.split("take about ")[1].split(" MB")[0])
    assert 140 <= megabytes <= 160 and "youbot_scene6.csv" in line and "metres and radians" in line
    assert proc.returncode == 130 and "Traceback" not in rest_err, rest_err
    assert not (tmp_path / "far" / "youbot_scene6.csv").exists()


def test_the_default_task_gets_no_such_line(sims):
    for name in ("k2", "ki0.3"):
        assert "far-fetched" not in sims[name][0].stderr


def cell_config(tmp_path: Path, max_run_s: float) -> Path:
    doc = yaml.safe_load(shipped_config("cell").read_text(encoding="utf-8"))
    doc["/**"]["ros__parameters"]["cell"]["max_run_s"] = max_run_s
    path = tmp_path / f"cell_{max_run_s:g}.yaml"
    path.write_text(yaml.safe_dump(doc), encoding="utf-8")
    return path


@pytest.mark.parametrize("max_run_s, warned", [(10.0, True), (60.0, False)])
def test_a_workcell_whose_max_run_s_is_too_short_is_warned_about_before_it_starts(tmp_path, max_run_s, warned):
    # youbot-launch checks before any node starts: an --out that holds a bag stops it right after the checks.
    (tmp_path / "out" / "bag").mkdir(parents=True)
    ran = run("youbot-launch", "--config", str(cell_config(tmp_path, max_run_s)), "--out", "out", cwd=tmp_path)
    assert ran.code == 2 and "already exists" in ran.stderr.splitlines()[-1], ran.stderr
    lines = [line for line in ran.stderr.splitlines() if "cell.max_run_s" in line]
    if warned:
        assert len(lines) == 1 and lines[0].startswith(
            "youbot-launch: warning: the workcell cannot finish within cell.max_run_s = 10 s"), ran.stderr
        least = float(lines[0].split("take at least ")[1].split(" s")[0])
        assert 10.0 < least <= 60.0
    else:
        assert lines == [], ran.stderr


def test_youbot_sim_warns_for_the_short_workcell_and_its_run_is_cut_off(tmp_path):
    ran = run("youbot-sim", "--config", str(cell_config(tmp_path, 10.0)), "--out", "out", "--quiet", cwd=tmp_path)
    assert [line for line in ran.stderr.splitlines() if "cell.max_run_s = 10 s" in line], ran.stderr
    assert ran.code == 1, ran.stdout  # the run could not finish: it fails, as the line said
