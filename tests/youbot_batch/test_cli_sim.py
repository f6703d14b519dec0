"""youbot-sim as a user runs it: the installed console script, in a subprocess, writing into tmp_path."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from youbot_core import shipped_config

# tests.required has checked that make setup installed it next to this interpreter.
EXE = str(Path(sys.executable).parent / "youbot-sim")
OUTPUTS = ("youbot_scene6.csv", "reference_scene8.csv", "xerr.csv", "xerr_ticks.csv", "xerr.png", "summary.json")
SUMMARY_KEYS = {
    "steps", "duration_s", "xerr_final_norm", "grasped", "cube_final", "cube_goal_position_error_m",
    "cube_goal_yaw_error_rad", "limited_joint_ticks", "speed_saturations", "settling_time_s",
}


def run(*args: str | Path, timeout: float = 120) -> subprocess.CompletedProcess:
    env = {**os.environ, "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
    return subprocess.run([EXE, "--quiet", *map(str, args)], capture_output=True, text=True, timeout=timeout, env=env)


@pytest.fixture(scope="module")
def fast_config(tmp_path_factory) -> Path:
    """The default task with a brisk reference (about 8.5 s instead of 21 s) so flag runs stay short.

    0.8 m/s, not faster: the first segment (2.6 s) must leave the controller time to converge
    from the default start (0.42 m, 40° off) before the grasp; at 1 m/s it is 2.1 s, too short.
    """
    doc = yaml.safe_load(shipped_config("default").read_text(encoding="utf-8"))
    doc["/**"]["ros__parameters"]["trajectory"].update(
        max_linear_speed=0.8, max_angular_speed=2.5, gripper_time=0.625, min_segment_time=0.2
    )
    path = tmp_path_factory.mktemp("cfg") / "fast.yaml"
    path.write_text(yaml.safe_dump(doc), encoding="utf-8")
    return path


@pytest.fixture(scope="module")
def default_run(tmp_path_factory) -> tuple[subprocess.CompletedProcess, Path]:
    out = tmp_path_factory.mktemp("default")
    return run("--out", out), out


@pytest.fixture(scope="module")
def fast_run(tmp_path_factory, fast_config) -> tuple[subprocess.CompletedProcess, Path]:
    out = tmp_path_factory.mktemp("fast")
    return run("--config", fast_config, "--out", out), out


def summary(out: Path) -> dict:
    return json.loads((out / "summary.json").read_text(encoding="utf-8"))


# --- the default run ---------------------------------------------------------------------------------


def test_default_run_exits_0_and_writes_the_five_files(default_run) -> None:
    proc, out = default_run
    assert proc.returncode == 0, proc.stderr
    assert "SUCCESS" in proc.stdout
    for name in OUTPUTS:
        assert (out / name).is_file() and (out / name).stat().st_size > 0, name


def test_scene6_csv_is_n_by_13_without_a_header(default_run) -> None:
    _, out = default_run
    lines = (out / "youbot_scene6.csv").read_text(encoding="utf-8").splitlines()
    rows = np.loadtxt(out / "youbot_scene6.csv", delimiter=",", ndmin=2)  # fails on a text header
    assert rows.shape == (len(lines), 13)
    assert rows.shape[0] == summary(out)["steps"] + 1
    assert set(np.unique(rows[:, 12])) <= {0.0, 1.0}
    # The first row is the shipped initial configuration, wheels at zero, gripper open.
    np.testing.assert_allclose(rows[0], [0.3, -0.3, 0.2, 0.0, -0.2, -0.6, -1.4, 0.0, 0, 0, 0, 0, 0])


def test_reference_scene8_csv_is_n_by_13(default_run) -> None:
    _, out = default_run
    ref = np.loadtxt(out / "reference_scene8.csv", delimiter=",", ndmin=2)
    assert ref.shape == (summary(out)["steps"] + 1, 13)


def test_xerr_ticks_csv_has_its_header_and_one_row_per_step(default_run) -> None:
    _, out = default_run
    lines = (out / "xerr_ticks.csv").read_text(encoding="utf-8").splitlines()
    assert lines[0] == "t,wx,wy,wz,vx,vy,vz"
    data = np.loadtxt(out / "xerr_ticks.csv", delimiter=",", skiprows=1, ndmin=2)
    assert data.shape == (summary(out)["steps"], 7)
    np.testing.assert_allclose(np.diff(data[:, 0]), 0.01, atol=1e-12)
    # xerr.csv is the same X_err, 6 numbers a row, no header (at k = 1 every tick is a frame).
    np.testing.assert_array_equal(np.loadtxt(out / "xerr.csv", delimiter=","), data[:, 1:])


def test_xerr_png_is_a_png(default_run) -> None:
    _, out = default_run
    assert (out / "xerr.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_summary_has_the_issue_keys(default_run) -> None:
    _, out = default_run
    s = summary(out)
    assert SUMMARY_KEYS <= set(s)
    assert s["grasped"] is True and isinstance(s["grasped"], bool)
    assert len(s["cube_final"]) == 3
    assert s["cube_goal_position_error_m"] < 0.01


# --- flags change the run ------------------------------------------------------------------------------


def test_fast_config_succeeds(fast_run) -> None:
    proc, out = fast_run
    assert proc.returncode == 0, proc.stderr + proc.stdout
    assert summary(out)["success"]


def xerr_of(out: Path) -> np.ndarray:
    return np.loadtxt(out / "xerr_ticks.csv", delimiter=",", skiprows=1, ndmin=2)[:, 1:]


@pytest.mark.parametrize(("flag", "value"), [("--kp", "3.5"), ("--ki", "0.5")])
def test_gain_flags_change_the_error_trace(tmp_path: Path, fast_config: Path, fast_run, flag: str, value: str) -> None:
    proc = run("--config", fast_config, flag, value, "--out", tmp_path)
    assert proc.returncode in (0, 1), proc.stderr
    base = xerr_of(fast_run[1])
    new = xerr_of(tmp_path)
    assert new.shape == base.shape
    np.testing.assert_array_equal(new[0], base[0])  # the same start ...
    assert np.abs(new - base).max() > 1e-3  # ... and a different response


def test_k_flag_changes_the_servo_rate(tmp_path: Path, fast_config: Path, fast_run) -> None:
    # k = 2: twice the rows (N = round(T·2/0.01) + 1) at dt = 0.005 s.
    proc = run("--config", fast_config, "--k", "2", "--out", tmp_path)
    assert proc.returncode == 0, proc.stderr
    s, base = summary(tmp_path), summary(fast_run[1])
    assert s["k"] == 2 and s["dt_s"] == 0.005
    assert s["steps"] == 2 * base["steps"]


def test_cube_flags_change_the_task(tmp_path: Path, fast_config: Path) -> None:
    proc = run("--config", fast_config, "--cube-initial", "1.2,0.3,0.2", "--cube-goal", "0.5,-1,-1.0",
               "--out", tmp_path)
    # (The brisk reference may not leave the loop time to converge here; the task itself must change.)
    assert proc.returncode in (0, 1), proc.stderr
    s = summary(tmp_path)
    np.testing.assert_allclose(s["cube_goal"], [0.5, -1.0, -1.0], atol=1e-12)
    # The reference's grasp (end of segment 2) is above the new cube start.
    ref = np.loadtxt(tmp_path / "reference_scene8.csv", delimiter=",")
    grasp_row = round(s["segment_starts_s"][2] / s["dt_s"])
    np.testing.assert_allclose(ref[grasp_row, 9:11], [1.2, 0.3], atol=1e-9)


def test_initial_config_flag_sets_the_first_row(tmp_path: Path, fast_config: Path) -> None:
    start = [0.1, -0.2, 0.1, 0.0, -0.3, -0.8, -1.2, 0.1]
    proc = run("--config", fast_config, "--initial-config", ",".join(map(str, start)), "--out", tmp_path)
    assert proc.returncode in (0, 1), proc.stderr
    rows = np.loadtxt(tmp_path / "youbot_scene6.csv", delimiter=",")
    np.testing.assert_allclose(rows[0, :8], start, atol=1e-15)


# --- bad input exits 2 with a one-line message naming the value --------------------------------------------


def assert_bad_input(proc: subprocess.CompletedProcess, *fragments: str) -> None:
    assert proc.returncode == 2, (proc.returncode, proc.stdout, proc.stderr)
    err = proc.stderr.strip()
    assert "Traceback" not in proc.stderr
    for fragment in fragments:
        assert fragment in err, err


def test_malformed_yaml_exits_2(tmp_path: Path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text("/**:\n  ros__parameters:\n    control:\n      kp: [2.0\n", encoding="utf-8")
    assert_bad_input(run("--config", bad, "--out", tmp_path / "o"), "bad.yaml", "is not valid YAML at line")
    assert not (tmp_path / "o").exists()


def test_unknown_key_exits_2(tmp_path: Path) -> None:
    bad = tmp_path / "unknown.yaml"
    bad.write_text("/**:\n  ros__parameters:\n    control:\n      kpp: 2.0\n", encoding="utf-8")
    assert_bad_input(run("--config", bad, "--out", tmp_path / "o"), "unknown parameter 'control.kpp'")


def test_k_zero_exits_2(tmp_path: Path) -> None:
    assert_bad_input(run("--k", "0", "--out", tmp_path), "'control.k' = 0", "must be >= 1")


def test_a_gain_past_its_declared_range_exits_2_before_it_overflows_the_twist(tmp_path: Path) -> None:
    """1e307 made the twist inf and numba's pinv raise (attack 8, F4): the declared ranges end at 1e9 and 1e12."""
    assert_bad_input(run("--kp", "1e307", "--out", tmp_path / "a"), "'control.kp' = 1e+307 is out of range",
                     "<= 1000000000.0")
    assert_bad_input(run("--ki", "1e13", "--out", tmp_path / "b"), "'control.ki' = 10000000000000.0 is out of range")
    tune = subprocess.run([str(Path(sys.executable).with_name("youbot-tune")), "--kp-range", "0:1e308:2",
                           "--ki-range", "0:0:1", "--out", str(tmp_path / "t")],
                          capture_output=True, text=True, timeout=60, check=False)
    assert_bad_input(tune, "--kp-range must have 0 <= a <= b <= 1e+09 (control.kp's range)")


@pytest.mark.parametrize("flag", ["--cube-initial", "--cube-goal", "--initial-config"])
@pytest.mark.parametrize("value", ["", " "])
def test_an_empty_pose_flag_is_refused_not_taken_for_the_shipped_task(tmp_path: Path, flag: str, value: str) -> None:
    """An unset shell variable (``--cube-goal "$GOAL"``) ran the default task and reported SUCCESS (attack 8, F6)."""
    assert_bad_input(run(f"{flag}={value}", "--out", tmp_path / "o"), f"{flag} must be", "comma-separated numbers")
    assert not (tmp_path / "o").exists()


def test_a_number_yaml_reads_as_text_is_refused_with_how_to_write_it(tmp_path: Path) -> None:
    bad = tmp_path / "slow.yaml"
    bad.write_text("/**:\n  ros__parameters:\n    trajectory:\n      max_linear_speed: 1e-1\n", encoding="utf-8")
    assert_bad_input(run("--config", bad, "--out", tmp_path / "o"), "'trajectory.max_linear_speed' = '1e-1'",
                     "(YAML 1.1 reads 1e-1 as text: write 1.0e-1)")


@pytest.mark.parametrize("section", ["controller_node", "/controller_node", "/**/controller_node"])
def test_a_node_section_that_sets_a_robot_group_is_refused(tmp_path: Path, section: str) -> None:
    """The graph's controller took it and youbot-sim, /task/config and replay did not (attack 8, F2)."""
    doc = yaml.safe_load(shipped_config("default").read_text(encoding="utf-8"))
    doc[section] = {"ros__parameters": {"control": {"kp": 6.0}}}
    path = tmp_path / "node_section.yaml"
    path.write_text(yaml.safe_dump(doc), encoding="utf-8")
    assert_bad_input(run("--config", path, "--out", tmp_path / "o"),
                     f"section '{section}' sets control.kp = 6.0, but the 'control' group is read from '/**'")


def test_nan_gain_exits_2(tmp_path: Path) -> None:
    assert_bad_input(run("--kp", "nan", "--out", tmp_path), "'control.kp' = nan", "finite")


def test_wrong_length_vector_exits_2(tmp_path: Path) -> None:
    assert_bad_input(run("--cube-goal", "1,2", "--out", tmp_path), "--cube-goal", "3", "'1,2'")


def test_non_numeric_vector_exits_2(tmp_path: Path) -> None:
    proc = run("--initial-config", "0,0,0,0,0,0,0,x", "--out", tmp_path)
    assert_bad_input(proc, "--initial-config", "'0,0,0,0,0,0,0,x'")


def test_unreachable_cube_exits_2(tmp_path: Path) -> None:
    # The cube is on the floor by construction, so lift the standoff instead: with the fingers
    # pointing straight down (pitch π) and the standoff 0.5 m above the grasp, the wrist would be at
    # 0.025 + 0.5 + 0.2176 = 0.743 m, above the arm's 0.536 m reach.
    doc = yaml.safe_load(shipped_config("default").read_text(encoding="utf-8"))
    doc["/**"]["ros__parameters"]["task"].update(standoff_height=0.5, grasp_pitch=math.pi)
    path = tmp_path / "unreachable.yaml"
    path.write_text(yaml.safe_dump(doc), encoding="utf-8")
    assert_bad_input(run("--config", path, "--out", tmp_path / "o"), "is unreachable", "the wrist would be at z")


def test_task_failure_exits_1(tmp_path: Path, fast_config: Path) -> None:
    # Kp = 0 from the default start (0.42 m and 40° off the reference): feedforward alone keeps the
    # initial error, so the gripper closes beside the cube and misses it.
    proc = run("--config", fast_config, "--kp", "0", "--out", tmp_path)
    assert proc.returncode == 1, proc.stderr
    assert "FAILED" in proc.stdout
    s = summary(tmp_path)
    assert s["success"] is False and s["grasped"] is False


def test_a_plan_that_leaves_the_arms_reach_between_key_poses_runs_with_one_warning_line(tmp_path: Path) -> None:
    """A far task: the screw path of the standoff segment rises above the reach (the key poses are
    within it). youbot-sim says so in one line, runs the task, and places the cube."""
    doc = yaml.safe_load(shipped_config("default").read_text(encoding="utf-8"))
    doc["/**"]["ros__parameters"]["task"].update(cube_initial=[2.5, 1.5, 0.5], cube_goal=[-2.0, -1.0, 1.0])
    doc["/**"]["ros__parameters"]["trajectory"].update(max_linear_speed=0.8, max_angular_speed=2.5)
    path = tmp_path / "far.yaml"
    path.write_text(yaml.safe_dump(doc), encoding="utf-8")
    proc = run("--config", path, "--out", tmp_path / "o")
    assert proc.returncode == 0, proc.stderr
    lines = [line for line in proc.stderr.splitlines() if "reach" in line]
    assert len(lines) == 1 and lines[0].startswith("youbot-sim: warning: the reference leaves the arm's reach on "), proc.stderr
    assert "segment standoff; the wrist up to z = " in lines[0] and "trajectory.path: cartesian" in lines[0]
    assert json.loads((tmp_path / "o" / "summary.json").read_text(encoding="utf-8"))["success"]
    doc["/**"]["ros__parameters"]["trajectory"]["path"] = "cartesian"  # what the warning suggests
    path.write_text(yaml.safe_dump(doc), encoding="utf-8")
    again = run("--config", path, "--out", tmp_path / "c")
    assert again.returncode == 0 and "reach" not in again.stderr, again.stderr


def test_a_run_that_latches_a_safe_stop_says_why_under_its_verdict(tmp_path: Path, fast_config: Path) -> None:
    """The textbook integral at Ki = 6 on a short reference overshoots the grasp: the gripper closes on
    nothing and the plant latches a safe stop; youbot-sim fails (exit 1) and prints the reason."""
    doc = yaml.safe_load(fast_config.read_text(encoding="utf-8"))
    doc["/**"]["ros__parameters"]["trajectory"].update(max_linear_speed=1.6, max_angular_speed=4.0,
                                                        gripper_time=0.625, min_segment_time=0.4)
    doc["/**"]["ros__parameters"]["control"].update(ki=6.0, anti_windup="none", kp=5.0)
    path = tmp_path / "overshoot.yaml"
    path.write_text(yaml.safe_dump(doc), encoding="utf-8")
    proc = run("--config", path, "--out", tmp_path / "o")
    summary = json.loads((tmp_path / "o" / "summary.json").read_text(encoding="utf-8"))
    assert proc.returncode == 1 and summary["safe_stop"], proc.stdout
    lines = proc.stdout.splitlines()
    assert lines[0].startswith("youbot-sim: FAILED")
    assert lines[1] == f"youbot-sim: the robot latched a safe stop: {summary['safe_stop']}"
