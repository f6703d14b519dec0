"""Every command-line tool takes a value that starts with a minus sign as a separate argument.

Stock argparse (Python 3.11, 3.12) reads ``--cube-goal -0.3,-1.1,2.0`` as a missing value
followed by an unknown option: "expected one argument". Each tool here is a real subprocess; a
value that starts with ``-`` must reach the tool's own check (or its use), never argparse's
"expected one argument" or "unrecognized arguments".
"""

from __future__ import annotations

import json

import pytest

from .conftest import run

ARGPARSE_TRAPS = ("expected one argument", "unrecognized arguments", "the following arguments are required")


def assert_not_argparse(ran) -> None:
    assert not any(trap in ran.stderr for trap in ARGPARSE_TRAPS), ran.stderr


def test_youbot_sim_takes_the_issues_negative_cube_goal(tmp_path):
    ran = run("youbot-sim", "--cube-initial", "1.2,0.6,0.5", "--cube-goal", "-0.3,-1.1,2.0", "--out", "out",
              cwd=tmp_path)
    assert_not_argparse(ran)
    assert ran.code == 0, ran.stderr
    summary = json.loads((tmp_path / "out" / "summary.json").read_text(encoding="utf-8"))
    assert summary["cube_goal"] == [-0.3, -1.1, 2.0] and summary["placed"]


def test_youbot_sim_negative_initial_config_reaches_the_range_check(tmp_path):
    ran = run("youbot-sim", "--initial-config", "-0.5,-1,-2,0,-0.2,-0.6,-1.4,0", "--kp", "-1", "--out", "o",
              cwd=tmp_path)
    assert_not_argparse(ran)
    assert ran.code == 2 and "kp" in ran.stderr and ran.stderr.count("\n") == 1, ran.stderr


def test_youbot_tune_negative_grid_start_reaches_its_check(tmp_path):
    ran = run("youbot-tune", "--kp-range", "-1:2:3", "--out", "t", cwd=tmp_path)
    assert_not_argparse(ran)
    assert ran.code == 2 and "--kp-range must have 0 <= a <= b" in ran.stderr, ran.stderr


@pytest.mark.parametrize("args, message", [
    (("--timeout", "-1e3"), "--timeout must be > 0 s, got -1000.0"),
    (("--k", "-2"), "--k must be an integer >= 1, got -2"),
])
def test_youbot_launch_negative_values_reach_its_checks(tmp_path, args, message):
    ran = run("youbot-launch", *args, "--out", "run", cwd=tmp_path)
    assert_not_argparse(ran)
    assert ran.code == 2 and message in ran.stderr, ran.stderr


def test_youbot_analyze_negative_tolerance_reaches_its_check(tmp_path):
    ran = run("youbot-analyze", "--compare", "a", "b", "--tol", "-1e-9", cwd=tmp_path)
    assert_not_argparse(ran)
    assert ran.code == 2 and "--tol must be >= 0, got -1e-09" in ran.stderr, ran.stderr


def test_youbot_bag_recover_takes_a_path_that_starts_with_a_minus(tmp_path):
    ran = run("youbot-bag-recover", "-1.mcap", cwd=tmp_path)
    assert_not_argparse(ran)
    assert ran.code == 2 and "'-1.mcap': no such file or directory" in ran.stderr, ran.stderr


def test_the_recorder_takes_a_bag_path_that_starts_with_a_minus(tmp_path):
    ran = run("recorder", "--out", "-1.5/bag", cwd=tmp_path)
    assert_not_argparse(ran)
    assert ran.code == 2 and "parent directory '-1.5' does not exist" in ran.stderr, ran.stderr


def test_lift_scenario_takes_a_file_name_that_starts_with_a_minus(tmp_path):
    (tmp_path / "-0.5.yaml").write_text("duration: 0.05\nevents: []\n", encoding="utf-8")
    ran = run("lift-scenario", "-0.5.yaml", cwd=tmp_path)
    assert_not_argparse(ran)
    assert ran.code == 0, ran.stderr
    lines = [json.loads(line) for line in ran.stdout.splitlines()]
    assert [round(r["t"], 2) for r in lines] == [0.0, 0.01, 0.02, 0.03, 0.04, 0.05]  # the file was read and run


def test_design_report_takes_no_argument_and_says_so_in_one_line(tmp_path):
    ran = run("design-report", "-0.5", cwd=tmp_path)
    assert ran.code == 2 and "unrecognized arguments: -0.5" in ran.stderr  # a value, refused as one


def test_bench_takes_an_output_directory_that_starts_with_a_minus(tmp_path):
    ran = run("bench/run.py", "--only", "NONE", "--out", "-1", cwd=tmp_path)
    assert_not_argparse(ran)
    assert ran.code == 0, ran.stderr
    assert json.loads((tmp_path / "-1" / "results.json").read_text(encoding="utf-8"))["results"] == []
