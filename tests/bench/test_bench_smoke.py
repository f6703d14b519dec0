"""The bench harness and its benchmarks at tiny sizes, so they cannot rot (no timings asserted)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "bench"))

import b1_control_step  # noqa: E402
import run as bench_run  # noqa: E402


def test_quick_run_writes_json_and_markdown_for_every_benchmark(tmp_path) -> None:
    # B3-B5 start the whole graph several times; test_graph_benchmarks_at_tiny_size covers one of them.
    proc = subprocess.run([sys.executable, str(ROOT / "bench" / "run.py"), "--quick", "--only", "B1,B2",
                           "--out", str(tmp_path)],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-3000:]
    data = json.loads((tmp_path / "results.json").read_text())
    ids = [r["id"] for r in data["results"]]
    assert ids == ["B1", "B2"]
    assert not any("error" in r for r in data["results"]), data
    md = (tmp_path / "results.md").read_text()
    assert md.startswith("| id | what | measured | target | met? |")
    assert "| B1 |" in md and "| B2 |" in md


def test_only_replaces_its_ids_in_an_existing_results_file(tmp_path) -> None:
    old = [{"id": i, "what": i, "measured": "old", "target": "-", "met": False} for i in ("B1", "B2", "B10")]
    (tmp_path / "results.json").write_text(json.dumps({"quick": False, "results": old}))
    fresh = [{"id": "B2", "what": "B2", "measured": "new", "target": "-", "met": True}]
    got = bench_run.merged(tmp_path / "results.json", fresh, quick=False)
    assert [(r["id"], r["measured"]) for r in got] == [("B1", "old"), ("B2", "new"), ("B10", "old")]
    # quick results never mix with full ones
    assert bench_run.merged(tmp_path / "results.json", fresh, quick=True) == fresh


def test_the_readme_bench_table_is_bench_results_md() -> None:
    """Every figure in the README's bench table comes from `make bench` (fix: `python bench/run.py --readme`)."""
    readme = bench_run.table_of((ROOT / "README.md").read_text(encoding="utf-8"))
    assert readme and readme == bench_run.table_of((ROOT / "bench" / "results.md").read_text(encoding="utf-8"))


def test_a_registered_benchmark_that_raises_is_reported_not_met() -> None:
    # A one-line registration of a module:function; a broken one must not hide the others.
    results = bench_run.run_all(quick=True, specs=["b1_control_step:no_such_function"])
    assert results[0]["met"] is False and "failed" in results[0]["measured"]
    # also when it is picked with --only: its id is the benchmark's, so the failure is kept, not dropped
    results = bench_run.run_all(quick=True, only={"B1"}, specs=["b1_control_step:no_such_function"])
    assert [r["id"] for r in results] == ["B1"] and results[0]["met"] is False


def test_b1_samples_are_exact_for_modern_robotics_and_the_textbook_step_equals_it() -> None:
    # B1's inputs avoid modern_robotics' NearZero shortcut: no joint angle and no error rotation in (0, 1e-6).
    from youbot_core import servo
    from youbot_core.control import ControlLaw
    from youbot_core.model import end_effector_pose
    from youbot_core.se3 import rotation_angle, trans_inv

    cfg, inputs = b1_control_step.samples(every=40, max_ticks=400)
    ctl = cfg.control
    law = ControlLaw(kp=ctl.kp, ki=ctl.ki, dt=cfg.dt, joint_limits=ctl.joint_limits)
    plant = servo.PlantStep(cfg.dt, cfg.plant.max_speed)
    for q, xd, xn, acc in inputs:
        assert not any(0.0 < abs(t) < b1_control_step.MR_NEAR_ZERO for t in q[3:8])
        assert rotation_angle((trans_inv(end_effector_pose(q)) @ xd)[:3, :3]) > 1e-3
        fb = servo.control_step(law, q, xd, xn, acc)
        ours = servo.next_state(q, fb.controls, plant)[0]
        theirs, controls = b1_control_step.mr_step(q, xd, xn, ctl.kp, ctl.ki, cfg.dt, acc, ctl.joint_limits,
                                                   cfg.plant.max_speed)
        np.testing.assert_allclose(fb.controls, controls, atol=1e-9, rtol=0)
        np.testing.assert_allclose(ours, theirs, atol=1e-9, rtol=0)


def test_graph_benchmark_b4_at_tiny_size_counts_every_message() -> None:
    import b4_recorder

    r = b4_recorder.run(quick=True)
    assert r["id"] == "B4" and r["lost"] == {}, r
    assert "overhead" in r


def test_demo_benchmark_b11_at_tiny_size_runs_make_demo_and_splits_its_time() -> None:
    """B11 runs ``make demo`` as a user does (a short task here) and reads youbot-launch's own line."""
    import b11_demo

    r = b11_demo.run(quick=True)
    assert r["id"] == "B11" and r["met"] is False  # a quick run never claims the target
    assert r["warm"] == []  # one make demo: the warm runs are the same _demo call
    run = r["first"]
    assert 0 < run["loop_s"] < run["launch_s"] < run["wall_s"], run
    assert run["sim_s"] > 0 and run["rest_s"] > 0
    assert "first" in r["measured"] and "no warm runs" in r["measured"]
    # The row a full run writes, from that run taken as its warm runs too: the median and its text.
    full = b11_demo.summary(run, [run, run, run], quick=False)
    assert full["warm_median"] == {k: float(v) for k, v in run.items()}
    assert "warm median of 3" in full["measured"] and f"min {run['wall_s']:.1f}" in full["measured"]
    assert full["met"] is (run["wall_s"] <= b11_demo.TARGET_WARM_S)


def test_profile_benchmark_b12_at_tiny_size_samples_both_busy_processes_in_their_spin_loop() -> None:
    """B12 attaches py-spy (requirements-dev.txt) to the controller and the plant of a real launch;
    every sample in the loop lands in one category, and both processes spend some of it publishing."""
    import b12_profile

    r = b12_profile.run(quick=True)
    assert r["id"] == "B12" and "profiles" in r, r["measured"]
    for name, p in r["profiles"].items():
        assert p["samples"] > 0 and abs(sum(p["shares"].values()) - 1.0) < 1e-9, (name, p)
        assert p["shares"].get("publish", 0) > 0, (name, p)


def test_recorder_writes_benchmark_b13_at_tiny_size_times_every_way_and_bounds_the_loss() -> None:
    """B13 writes the same messages every way; the shipped way and the append log lose nothing taken."""
    import b13_recorder_writes

    r = b13_recorder_writes.run(quick=True)
    assert r["id"] == "B13" and set(r["ways"]) == set(b13_recorder_writes.WAYS)
    assert r["ways"]["chunk per message"]["at_risk"] <= 1 and r["ways"]["append log"]["at_risk"] == 0
    assert r["ways"]["buffered"]["at_risk"] > r["ways"]["chunk per tick"]["at_risk"] > 1
    assert all(w["writes_s"] > 0 and w["close_s"] > 0 for w in r["ways"].values())


def test_launch_phases_benchmark_b15_splits_one_real_launch_into_phases_that_add_up(tmp_path) -> None:
    """B15's split of a launch (here one run with the shipped profile, not the full pair of ways): every phase is
    positive and they add up to the whole; the profile that sets no default is one Fast DDS accepts."""
    import b15_launch_phases
    from graph_runs import short_config

    p = b15_launch_phases.phases(short_config(tmp_path, faster=3.0), None)
    assert set(p) == set(b15_launch_phases.PHASES) and all(v > 0 for v in p.values()), p
    parts = p["start_to_plan_s"] + p["plan_to_first_tick_s"] + p["loop_s"] + p["last_tick_to_exit_s"]
    assert abs(parts - p["total_s"]) < 1e-6, p
    log = tmp_path / "other.log"
    log.write_text("[INFO] [1.5] [trajectory_node]: something else\n", encoding="utf-8")
    with pytest.raises(RuntimeError, match="no line with 'plan:'"):
        b15_launch_phases._stamp(log, "plan:")
