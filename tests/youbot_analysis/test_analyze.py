"""youbot-analyze on bags recorded from real simulate runs: the capstone files equal youbot-sim's."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from youbot_core.outputs import ticks_per_frame
from youbot_core.sim_config import SimConfig, shipped_config
from youbot_core.simulate import simulate
from youbot_core.trajectory import SEGMENT_NAMES

from bagfixture import cube_track, write_sim_bag
from youbot_analysis import report, signals
from youbot_analysis.bag import read_bag
from youbot_analysis.cli import main as analyze_main
from youbot_analysis.plots import JOINTS_AXES, LIFT_AXES, joints_figure, lift_figure

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def run_cli(*args: str) -> subprocess.CompletedProcess:
    """youbot-analyze as a real subprocess."""
    env = {**os.environ, "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
    return subprocess.run([sys.executable, "-m", "youbot_analysis.cli", *args], capture_output=True,
                          text=True, env=env, timeout=300, check=False)


def assert_same_summary(got: dict, want: dict) -> None:
    assert got.keys() == want.keys()
    for key, w in want.items():
        g = got[key]
        if isinstance(w, float) or (isinstance(w, list) and w and isinstance(w[0], float)):
            assert np.allclose(g, w, rtol=0, atol=1e-9), key
        else:
            assert g == w, key


@pytest.fixture(scope="module")
def analysed(default_bag, tmp_path_factory) -> tuple[subprocess.CompletedProcess, Path]:
    out = tmp_path_factory.mktemp("analysis")
    return run_cli(str(default_bag), "--out", str(out)), out


def test_summary_equals_youbot_sim(analysed, sim_out):
    proc, out = analysed
    assert proc.returncode == 0, proc.stderr
    got = json.loads((out / "summary.json").read_text())
    want = json.loads((sim_out / "summary.json").read_text())
    assert_same_summary(got, want)
    assert got["success"] and got["grasped"] and got["placed"]
    assert "SUCCESS" in proc.stdout and "report.md" in proc.stdout


@pytest.mark.parametrize("name", ["youbot_scene6.csv", "reference_scene8.csv", "xerr.csv", "xerr_ticks.csv"])
def test_csvs_equal_youbot_sim(analysed, sim_out, name):
    _, out = analysed
    skip = 1 if name == "xerr_ticks.csv" else 0
    got = np.loadtxt(out / name, delimiter=",", skiprows=skip)
    want = np.loadtxt(sim_out / name, delimiter=",", skiprows=skip)
    assert got.shape == want.shape
    assert np.max(np.abs(got - want)) <= 1e-9
    if skip:
        assert (out / name).read_text().splitlines()[0] == (sim_out / name).read_text().splitlines()[0]


def test_report_contents(analysed, sim_out):
    _, out = analysed
    want = json.loads((sim_out / "summary.json").read_text())
    hits, ticks = want["limited_joint_ticks"], want["steps"] + 1
    text = (out / "report.md").read_text()
    assert "**SUCCESS**" in text and "placement error" in text
    assert "settling time" in text and "| vz |" in text and "overshoot" in text
    assert f"limited joints (ticks with an arm joint at its limit): {hits}" in text
    assert "No lift topics in this bag." in text
    assert f"| /joint_states | sensor_msgs/msg/JointState | {ticks} |" in text
    assert "Lockstep recording" in text
    assert "truncated" not in text


def test_pngs_are_valid(analysed):
    import matplotlib.image as mpimg

    _, out = analysed
    for name in ("xerr.png", "joints.png"):
        data = (out / name).read_bytes()
        assert data[:8] == PNG_MAGIC and len(data) > 10_000
        img = mpimg.imread(out / name)
        assert img.shape[0] > 300 and img.shape[1] > 500 and np.std(img) > 0.01  # not blank
    assert not (out / "lift.png").exists()


def test_joints_figure_axes_and_labels(default_bag):
    sig = signals.extract(read_bag(default_bag))
    fig = joints_figure(sig)
    assert len(fig.axes) == JOINTS_AXES == 6
    for ax in fig.axes:
        assert "(rad" in ax.get_ylabel()
        # the eight segment boundaries are marked
        assert sum(1 for line in ax.get_lines() if line.get_linestyle() == "--") == len(SEGMENT_NAMES)
    assert fig.axes[-1].get_xlabel() == "time (s)"
    assert len(fig.legends) == 1  # one legend for all the panels, below them


def test_lift_bag(lift_bag, tmp_path, sim_out):
    out = tmp_path / "out"
    assert analyze_main([str(lift_bag), "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    lift = summary.pop("lift")
    assert_same_summary(summary, json.loads((sim_out / "summary.json").read_text()))
    cycle = lift["cycle_s"]
    assert all(cycle[p] is not None and cycle[p] > 0 for p in ("clamp", "raise", "hold", "lower", "release"))
    assert cycle["hold"] == pytest.approx(2.0, abs=0.02)  # seq_hold_s
    commands = [e["detail"] for e in lift["events"] if e["kind"] == "command"]
    assert commands == ["clamp", "raise", "stop", "lower", "release"]
    assert lift["final_state"] == "UNCLAMPED"
    assert (out / "lift.png").read_bytes()[:8] == PNG_MAGIC
    text = (out / "report.md").read_text()
    assert "| raise |" in text and "No lift topics" not in text
    sig = signals.extract(read_bag(lift_bag))
    fig = lift_figure(sig.lift, lift["events"])
    assert len(fig.axes) == LIFT_AXES
    assert [ax.get_ylabel() for ax in fig.axes] == ["position (m)", "pressure (MPa)", "coil / switch (on = high)"]
    # Signals and states are published on change: each holds until the run's end, the last state tick.
    assert sig.lift.end_s >= sig.times[-1]
    final = report.state_spans(*sig.lift.states, end_s=sig.lift.end_s)[-1]
    assert final.state == "UNCLAMPED" and final.end_s == sig.lift.end_s > final.start_s
    coils = [line for line in fig.axes[2].get_lines() if line.get_label() in {n.upper() for n in signals.LIFT_BOOLS}]
    assert coils and all(line.get_xdata()[-1] == sig.lift.end_s for line in coils)


def test_bag_without_config_falls_back_to_defaults(tmp_path, default_cfg, default_run, sim_out):
    bag = write_sim_bag(tmp_path / "noconfig", default_cfg, default_run, with_config=False, with_result=False)
    out = tmp_path / "out"
    assert analyze_main([str(bag), "--out", str(out)]) == 0
    assert_same_summary(json.loads((out / "summary.json").read_text()),
                        json.loads((sim_out / "summary.json").read_text()))
    text = (out / "report.md").read_text()
    assert "no /task/config in the bag: youbot_core SimConfig defaults assumed" in text
    assert "no /plant/result" in text


@pytest.mark.parametrize("name,k", [("default", 1), ("newtask", 2), ("overshoot", 1)])
def test_segment_starts_from_rows_match_the_plan(name, k):
    cfg = SimConfig.from_file(shipped_config(name)).override("control", k=k)
    plan = signals.plan_of(cfg)
    got = signals.segment_starts_from_rows(plan.rows, plan.dt)
    assert got == pytest.approx(list(plan.segment_starts_s), abs=1e-12)


def test_grasp_and_place_from_the_cube_track(default_cfg, default_run):
    track = cube_track(default_cfg, default_run)
    assert signals.grasp_and_place(track, default_run.gripper) == (True, True)
    # the gripper never closes: the cube never moves
    assert signals.grasp_and_place([track[0]] * len(track), np.zeros(len(track))) == (False, False)
    # the recording stops while the cube is carried: grasped, not placed
    mid = int(np.argmax(default_run.gripper)) + 300
    assert signals.grasp_and_place(track[:mid], default_run.gripper[:mid]) == (True, False)


def test_realtime_bag_reports_latency(tmp_path, default_cfg, default_run):
    bag = write_sim_bag(tmp_path / "rt", default_cfg, default_run, realtime_jitter_ns=2_000_000)
    out = tmp_path / "out"
    assert analyze_main([str(bag), "--out", str(out)]) == 0
    text = (out / "report.md").read_text()
    assert "latency header stamp -> log time" in text and "| /joint_states | mean" in text
    sig = signals.extract(read_bag(bag))
    lat = sig.latency_ns["/joint_states"]
    assert 0 <= lat.min() and lat.max() < 2_000_000 and lat.mean() > 0


def test_a_realtime_bag_with_missed_controller_ticks_keeps_every_tick_and_marks_the_holes(tmp_path, default_cfg,
                                                                                         default_run):
    """Holes in /ee_error (a realtime controller that missed ticks: in the middle, in a row, the last step) are
    NaN rows of xerr.csv at their ticks, counted in summary.json and said in the report; every other row is the
    run's, and the capstone files span the whole run (no cut at the first hole)."""
    n = len(default_run.configs)
    holes = frozenset({425, 900, 901, 902, n - 2})
    bag = write_sim_bag(tmp_path / "rt", default_cfg, default_run, realtime_jitter_ns=2_000_000,
                        missing_error_ticks=holes)
    out = tmp_path / "out"
    assert analyze_main([str(bag), "--out", str(out), "--no-animation"]) == 0
    table = np.genfromtxt(out / "xerr_ticks.csv", delimiter=",", skip_header=1)  # every tick, with its time
    assert table.shape == (n - 1, 7)
    # The capstone's file: 6 numbers a row, one row per 0.01 s frame (every k-th tick), a hole a NaN row there too.
    graded = np.loadtxt(out / "xerr.csv", delimiter=",", ndmin=2)
    np.testing.assert_array_equal(graded, table[::ticks_per_frame(default_cfg.dt), 1:])
    np.testing.assert_allclose(table[:, 0], np.arange(n - 1) * default_cfg.dt, rtol=0, atol=1e-12)
    missing = np.isnan(table[:, 1:]).all(axis=1)
    assert set(np.nonzero(missing)[0]) == holes and not np.isnan(table[~missing, 1:]).any()
    np.testing.assert_allclose(table[~missing, 1:], default_run.xerr[~missing], rtol=0, atol=1e-12)
    assert len(np.loadtxt(out / "youbot_scene6.csv", delimiter=",")) == n
    summary = json.loads((out / "summary.json").read_text())
    assert summary["xerr_missing_steps"] == len(holes) and summary["steps"] == n - 1
    assert summary["xerr_final_norm"] == pytest.approx(float(np.linalg.norm(default_run.xerr[n - 3])), abs=1e-12)
    assert f"X_err was not recorded at {len(holes)} of {n - 1} steps" in (out / "report.md").read_text()


def test_overshoot_of_an_underdamped_error():
    t = np.arange(0, 10, 0.01)
    e = np.exp(-0.5 * t) * np.cos(2 * t)  # first minimum at tan(2t) = -1/4 -> t ≈ 1.4474 s
    t_min = (math.pi - math.atan(0.25)) / 2
    assert float(report.overshoot(e)) == pytest.approx(-np.exp(-0.5 * t_min) * np.cos(2 * t_min), abs=1e-4)


def test_the_report_carries_the_gain_check_for_slow_gains_only(tmp_path, analysed) -> None:
    # Kp = 0.3 leaves the start error above the threshold at the end of segment 1; the default gains settle.
    cfg = SimConfig.from_file(shipped_config("default")).override("control", kp=0.3)
    bag = write_sim_bag(tmp_path / "slow", cfg, simulate(cfg))
    out = tmp_path / "out"
    assert analyze_main([str(bag), "--out", str(out)]) == 0
    lines = [line for line in (out / "report.md").read_text().splitlines() if "Gain check" in line]
    assert len(lines) == 1 and "warning: Kp = 0.3, Ki = 0 (anti_windup clamp) leave the start error" in lines[0]
    assert "Gain check" not in (analysed[1] / "report.md").read_text()
