"""youbot-analyze's errors (exit 2, one line), truncated bags, and --compare."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from rosbags.rosbag2 import StoragePlugin, Writer

from youbot_core.simulate import simulate

from bagfixture import TS, write_sim_bag
from youbot_analysis.cli import main as analyze_main


def run_cli(*args: str) -> subprocess.CompletedProcess:
    env = {**os.environ, "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
    return subprocess.run([sys.executable, "-m", "youbot_analysis.cli", *args], capture_output=True,
                          text=True, env=env, timeout=300, check=False)


def assert_one_line_error(proc: subprocess.CompletedProcess, *words: str) -> None:
    assert proc.returncode == 2, proc.stdout + proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("youbot-analyze: error: "), proc.stderr
    assert "Traceback" not in proc.stderr
    for w in words:
        assert w in lines[0]


def test_path_that_does_not_exist(tmp_path):
    assert_one_line_error(run_cli(str(tmp_path / "nope"), "--out", str(tmp_path / "o")), "no such file")


def test_missing_topic(tmp_path, default_cfg, default_run):
    bag = write_sim_bag(tmp_path / "b", default_cfg, default_run, skip_topics=("/ee_error",))
    assert_one_line_error(run_cli(str(bag), "--out", str(tmp_path / "o")), "/ee_error")


def test_empty_bag(tmp_path):
    bag = tmp_path / "empty"
    with Writer(bag, version=9, storage_plugin=StoragePlugin.MCAP) as w:
        w.add_connection("/joint_states", "sensor_msgs/msg/JointState", typestore=TS)
    assert_one_line_error(run_cli(str(bag), "--out", str(tmp_path / "o")), "empty")


def test_corrupt_file(tmp_path):
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(b"not an mcap file at all" * 50)
    assert_one_line_error(run_cli(str(bad), "--out", str(tmp_path / "o")), "not a readable bag")


def test_directory_that_is_not_a_bag(tmp_path):
    assert_one_line_error(run_cli(str(tmp_path), "--out", str(tmp_path / "o")), "not a bag")


def test_truncated_bag_is_analysed_as_far_as_readable(tmp_path, default_bag, default_run):
    mcap = next(default_bag.glob("*.mcap"))
    data = mcap.read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: len(data) // 2])  # a killed recorder: no summary, no footer
    out = tmp_path / "o"
    proc = run_cli(str(cut), "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    assert "TRUNCATED" in proc.stdout
    text = (out / "report.md").read_text()
    assert "**The bag is truncated**" in text
    summary = json.loads((out / "summary.json").read_text())
    assert 0 < summary["steps"] < len(default_run.xerr)
    assert (out / "youbot_scene6.csv").read_text().count("\n") == summary["steps"] + 1


def test_a_controller_that_missed_the_first_states(tmp_path, default_cfg, default_run):
    """A realtime controller can start a tick or two late (seen in a docker realtime demo): the
    analysis starts the run at its first step instead of refusing the bag."""
    late = 2
    bag = write_sim_bag(tmp_path / "late", default_cfg, default_run, late_controller_ticks=late)
    out = tmp_path / "o"
    assert analyze_main([str(bag), "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["steps"] == len(default_run.xerr) - late
    rows = (out / "xerr_ticks.csv").read_text().strip().splitlines()
    assert rows[0].startswith("t,") and len(rows) == summary["steps"] + 1
    first = [float(v) for v in rows[1].split(",")[1:]]
    assert first == pytest.approx(list(default_run.xerr[late]), abs=1e-12)


def test_truncated_rosbag2_directory_without_metadata(tmp_path, default_bag):
    """A killed recorder also never writes metadata.yaml."""
    bag = tmp_path / "killed"
    bag.mkdir()
    data = next(default_bag.glob("*.mcap")).read_bytes()
    (bag / "killed_0.mcap").write_bytes(data[: 2 * len(data) // 3])
    assert analyze_main([str(bag), "--out", str(tmp_path / "o")]) == 0
    assert "truncated" in (tmp_path / "o" / "report.md").read_text()


def test_compare_identical_runs(tmp_path, default_cfg, default_bag):
    again = write_sim_bag(tmp_path / "again", default_cfg, simulate(default_cfg))
    proc = run_cli("--compare", str(default_bag), str(again))
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert proc.stdout.strip().splitlines()[-1].startswith("overall: identical")
    assert "/ee_error" in proc.stdout and "different" not in proc.stdout


def test_compare_after_a_gain_change(tmp_path, default_cfg, default_bag):
    cfg = default_cfg.override("control", kp=3.0)
    other = write_sim_bag(tmp_path / "kp3", cfg, simulate(cfg))
    proc = run_cli("--compare", str(default_bag), str(other), "--tol", "1e-6")
    assert proc.returncode == 1, proc.stdout + proc.stderr
    assert proc.stdout.strip().splitlines()[-1].startswith("overall: different")
    lines = [ln for ln in proc.stdout.splitlines() if ln.startswith("/ee_error ") and "twist.linear.x" in ln]
    assert len(lines) == 1 and lines[0].rstrip().endswith("different")
    # the first tick's error is the same (same start); it diverges from the second tick on
    assert "0.0100 s" in lines[0]
    # and the config topic says why
    assert any(ln.startswith("/task/config ") and "different" in ln for ln in proc.stdout.splitlines())


def test_compare_within_tolerance(tmp_path, default_bag, default_cfg, default_run):
    import numpy as np
    from dataclasses import replace

    nudged = replace(default_run, xerr=default_run.xerr + 1e-12)
    other = write_sim_bag(tmp_path / "nudged", default_cfg, nudged)
    assert analyze_main(["--compare", str(default_bag), str(other)]) == 0
    assert analyze_main(["--compare", str(default_bag), str(other), "--tol", "0"]) == 1
    assert np.all(np.isfinite(nudged.xerr))


def test_compare_needs_readable_bags(tmp_path, default_bag):
    assert_one_line_error(run_cli("--compare", str(default_bag), str(tmp_path / "missing")), "no such file")


def test_equal_infinities_are_the_same_signal_and_an_inf_against_a_number_differs():
    """A controller that commanded ±inf (the plant held) recorded a bag that compared "different" with itself
    (attack 8, F3: inf - inf is NaN)."""
    from dataclasses import dataclass

    from youbot_analysis.compare import DIFFERENT, IDENTICAL, compare_topic

    @dataclass
    class Velocities:  # a message as the bag readers give it (a dataclass), without a header
        velocity: list

    def msgs(values):
        return [(k, Velocities(list(v))) for k, v in enumerate(values)]

    inf, nan = float("inf"), float("nan")
    same = compare_topic("/x", msgs([(inf, nan), (-inf, 1.0)]), msgs([(inf, nan), (-inf, 1.0)]), 0.0)
    assert {d.verdict for d in same} == {IDENTICAL}, same
    other = compare_topic("/x", msgs([(inf, 1.0)]), msgs([(1e308, 1.0)]), 1e-9)
    assert {d.signal: d.verdict for d in other}["velocity[0]"] == DIFFERENT
