"""Regression by replay on the default run: what ``make demo`` records, replayed into fresh nodes.

One multi-process ``youbot-launch`` of the default config (the lift running) is recorded; a
fresh ``odometry_node`` and a fresh ``controller_node`` are then replayed with ``youbot-replay``
against it. Each must reproduce the recorded outputs to 1e-9: the tool's own verdict, and an
independent check here that reads both bags with rosbags and compares the arrays.
"""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import numpy as np
import pytest
import yaml

import rclpy  # noqa: F401 - tests.required checks it imports

from youbot_core.sim_config import SimConfig, shipped_config
from youbot_core.stamps import stamp_to_ns

from ..youbot_bringup.bags import read_anyreader
from .replay_helpers import GUARD_S, cli, column, stamps_ns

TOL = 1e-9
# The default run is the session's (tests/conftest.py: shared_default_launch), shared with tests/youbot_bringup/test_launcher.py.
pytestmark = pytest.mark.xdist_group("default_launch")


@pytest.fixture(scope="module")
def default_run(tmp_path_factory, shared_default_launch) -> dict:
    """``youbot-launch --out DIR`` of the default config: the session's run (tests/conftest.py), which
    tests/youbot_bringup/test_launcher.py checks; the replays write beside it, into this module's ``base``."""
    base = tmp_path_factory.mktemp("default")
    proc = shared_default_launch["proc"]
    assert proc.returncode == 0, proc.stderr
    bag = shared_default_launch["out"] / "bag"
    msgs, _ = read_anyreader(bag)
    return {"bag": bag, "base": base, "msgs": msgs}


def replay(default_run, node: str, name: str, *extra: object) -> tuple[subprocess.CompletedProcess, dict]:
    out = default_run["base"] / name
    proc = cli("youbot-replay", default_run["bag"], "--node", node, "--out", out, "--tol", TOL, *extra)
    msgs, _ = read_anyreader(out / "bag") if (out / "bag" / "metadata.yaml").is_file() else ({}, {})
    return proc, {"out": out, "msgs": msgs}


@pytest.fixture(scope="module")
def odometry(default_run):
    return replay(default_run, "odometry_node", "odometry")


@pytest.fixture(scope="module")
def controller(default_run):
    return replay(default_run, "controller_node", "controller")


def test_odometry_replay_of_the_default_run_reproduces_the_recorded_odom_to_1e9(default_run, odometry) -> None:
    proc, replayed = odometry
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "inputs /clock, /joint_states; outputs /diagnostics, /odom" in proc.stdout
    assert "youbot-replay: IDENTICAL to the recording within --tol 1e-09 on /diagnostics, /odom" in proc.stdout
    recorded, ours = default_run["msgs"]["/odom"], replayed["msgs"]["/odom"]
    n_ticks = len(default_run["msgs"]["/joint_states"])
    assert len(ours) == len(recorded) == n_ticks  # one /odom per joint state, the default task's 2120
    assert stamps_ns(ours) == stamps_ns(recorded)
    for get in (lambda m: [m.pose.pose.position.x, m.pose.pose.position.y, m.pose.pose.orientation.z,
                           m.pose.pose.orientation.w],
                lambda m: [m.twist.twist.linear.x, m.twist.twist.linear.y, m.twist.twist.angular.z],
                lambda m: m.pose.covariance):
        assert np.max(np.abs(column(ours, get) - column(recorded, get))) <= TOL


def test_the_replayed_node_got_the_recorded_task_config_as_its_parameters(default_run, odometry) -> None:
    proc, replayed = odometry
    assert "parameters from the recording's /task/config" in proc.stdout
    doc = yaml.safe_load((replayed["out"] / "params.yaml").read_text(encoding="utf-8"))["/**"]["ros__parameters"]
    default = SimConfig.from_file(shipped_config("default"))
    assert doc["task"]["initial_config"] == list(default.task.initial_config)
    assert doc["control"]["kp"] == default.control.kp and doc["use_sim_time"] is True


def test_controller_replay_of_the_default_run_reproduces_the_recorded_commands_to_1e9(default_run, controller) -> None:
    proc, replayed = controller
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "inputs /clock, /joint_states, /odom, /reference/current;" in proc.stdout
    assert "IDENTICAL to the recording within --tol 1e-09 on /arm/command, /cmd_vel, /diagnostics, " \
           "/ee_error" in proc.stdout
    rec, ours = default_run["msgs"], replayed["msgs"]
    n_commands = len(rec["/reference/current"])  # one command per reference tick: 2119
    for topic, get in (("/arm/command", lambda m: m.velocity[:5]), ("/arm/command", lambda m: m.position[5:]),
                       ("/cmd_vel", lambda m: [m.twist.linear.x, m.twist.linear.y, m.twist.angular.z]),
                       ("/ee_error", lambda m: [m.twist.angular.x, m.twist.angular.y, m.twist.angular.z,
                                                m.twist.linear.x, m.twist.linear.y, m.twist.linear.z])):
        assert len(ours[topic]) == len(rec[topic]) == n_commands, topic
        assert np.max(np.abs(column(ours[topic], get) - column(rec[topic], get))) <= TOL, topic
    assert stamps_ns(ours["/arm/command"]) == stamps_ns(rec["/arm/command"])


def test_controller_diagnostics_are_compared_per_node_the_lifts_are_left_out(default_run, controller) -> None:
    """The recorded /diagnostics also hold the lift's statuses (same stamps): only the controller's count."""
    _, replayed = controller
    names = {s.name for _, m in default_run["msgs"]["/diagnostics"] for s in m.status}
    assert {"lift_node: interlock", "controller_node: joint_limit"} <= names
    ours = replayed["msgs"]["/diagnostics"]
    own = [m for _, m in default_run["msgs"]["/diagnostics"] if m.status[0].name.startswith("controller_node:")]
    assert len(ours) == len(own) > 0  # its health at 1 Hz, the starts and ends of joint-limit avoidance
    assert {s.name for _, m in ours for s in m.status} == {"controller_node: health", "controller_node: joint_limit"}


def test_the_controllers_joint_limit_status_goes_out_at_each_change_and_once_a_second_between(default_run) -> None:
    """Aggregated diagnostics on the default run, against the batch run's holds: one array at every
    tick whose held joints differ from the tick before (from the first hold on), and one at its first tick
    and every whole second of ticks (NodeDiagnostics' period: its health, OK, goes out from the start, as
    diagnostic_updater's does), and nothing else from the controller."""
    from youbot_core.simulate import simulate
    from youbot_ros.convert import ns_to_tick
    from youbot_ros.diagnostics import PERIOD_NS

    cfg = SimConfig.from_file(shipped_config("default"))
    limited = simulate(cfg).limited  # (steps, 5): the joints held at each controlled tick
    held = [tuple(np.nonzero(row)[0]) for row in limited]
    first = next(t for t, h in enumerate(held) if h)
    changes = [t for t in range(first, len(held)) if t == first or held[t] != held[t - 1]]
    per_period = round(PERIOD_NS * cfg.control.k / 10_000_000)  # ticks of 0.01/k s in a period
    periods = [0, *range(per_period, len(held), per_period)]
    ours = [m for _, m in default_run["msgs"]["/diagnostics"] if m.status[0].name.startswith("controller_node:")]
    ticks = sorted(ns_to_tick(stamp_to_ns(m.header.stamp.sec, m.header.stamp.nanosec), cfg.control.k) for m in ours)
    assert ticks == sorted(changes + periods)
    assert len(ours) < int(limited.any(axis=1).sum()) / 3  # fewer than one array per held tick, by far


README = Path(__file__).resolve().parents[2] / "README.md"
KP_EXAMPLE = "With K_p = 5 instead of the recorded 2 on the default run:"


def readme_kp_example() -> list[str]:
    """The lines of the README's changed-gain example (its code block after KP_EXAMPLE), '...' left out."""
    text = README.read_text(encoding="utf-8")
    block = text[text.index(KP_EXAMPLE):].split("```")[1]
    return [line for line in block.strip().splitlines() if line != "..."]


def test_a_changed_kp_is_reported_naming_the_first_diverging_signal_and_its_time(default_run, tmp_path) -> None:
    """K_p 2 (recorded) -> 5: the commands differ from tick 0 on; the README shows exactly this output.

    At t = 0 the robot starts off the reference (X_err != 0), so V = [Ad]V_d + K_p X_err changes
    with K_p at once. The replay is open loop (the node sees the recorded states, not the effect of
    its own commands), so X_err, /ee_error, does not change at all.
    """
    params = tmp_path / "kp5.yaml"
    params.write_text("/**:\n  ros__parameters:\n    control:\n      kp: 5.0\n", encoding="utf-8")
    proc, _ = replay(default_run, "controller_node", "kp5", "--params", params)
    assert proc.returncode == 1, proc.stdout + proc.stderr
    assert f"then {params} (it changes control.kp 2.0 -> 5.0)" in proc.stdout
    first = re.search(r"youbot-replay: DIFFERENT: first divergence (\S+) (\S+) at (\S+) s", proc.stdout)
    assert first is not None, proc.stdout
    topic, signal_name, at = first.groups()
    assert topic in ("/arm/command", "/cmd_vel") and float(at) == 0.0
    assert re.search(rf"^{re.escape(topic)}\s+{re.escape(signal_name)}\s.*0\.0000 s\s+different$", proc.stdout, re.M)
    assert re.search(r"^/ee_error\s+all \d+ signals .* identical$", proc.stdout, re.M)
    assert (default_run["base"] / "kp5" / "compare.txt").read_text(encoding="utf-8").strip().endswith(
        proc.stdout.strip().splitlines()[-1])
    # The README's example is this run's output (paths aside).
    lines = proc.stdout.splitlines()
    for line in readme_kp_example():
        pattern = re.escape(line).replace(r"\.\.\./", r".*/").replace(re.escape("kp5.yaml"), r"\S*kp5\.yaml")
        assert any(re.fullmatch(pattern, got) for got in lines), (line, proc.stdout)


def test_lift_node_replays_identically_with_the_runs_own_params_file(default_run) -> None:
    """The lift's sequence lives in its own params section, not in /task/config: --params supplies it."""
    proc, replayed = replay(default_run, "lift_node", "lift", "--params", default_run["bag"].parent / "params.yaml")
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "sets " in proc.stdout and "parameters the recording does not have" in proc.stdout
    assert "IDENTICAL to the recording" in proc.stdout
    rec, ours = default_run["msgs"], replayed["msgs"]
    assert len(ours["/lift/state"]) == len(rec["/lift/state"]) > 1  # published on change: each mode of the cycle
    assert [list(m.name) for _, m in ours["/lift/state"]] == [list(m.name) for _, m in rec["/lift/state"]]


def test_two_lockstep_default_runs_print_identical_lines_lift_cycle_included(default_run, tmp_path) -> None:
    """Issue 32: the analysis reads the lift's stamps, never the recorder's receive times, so a second
    lockstep run of the default task prints exactly the lines of the first (before, the lift cycle
    differed by a tick: ``raise 5.90 s`` against ``5.91 s``)."""
    again = cli("youbot-launch", "--out", tmp_path / "again", timeout=GUARD_S)
    assert again.returncode == 0, again.stderr
    printed = []
    for bag in (default_run["bag"], tmp_path / "again" / "bag"):
        out = tmp_path / f"analysis_{len(printed)}"
        proc = cli("youbot-analyze", bag, "--out", out, "--no-animation")
        assert proc.returncode == 0, proc.stdout + proc.stderr
        # The lines that name the output files differ by their directory only.
        printed.append([line.replace(str(out), "OUT") for line in proc.stdout.splitlines()])
    assert any(line.startswith("youbot-analyze: lift cycle: clamp ") for line in printed[0]), printed[0]
    assert printed[0] == printed[1]
