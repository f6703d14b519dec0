"""The bench harness and its benchmarks at tiny sizes, so they cannot rot (no timings asserted)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np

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
    assert "| B1 |" in md and "| B2 |" in md and "where the time goes" in md


def test_a_registered_benchmark_that_raises_is_reported_not_met() -> None:
    # A one-line registration of a module:function; a broken one must not hide the others.
    results = bench_run.run_all(quick=True, specs=["b1_control_step:no_such_function"])
    assert results[0]["met"] is False and "failed" in results[0]["measured"]


def test_mr_step_equals_ours_on_a_plain_state() -> None:
    # A state where no rotation is below modern_robotics' NearZero threshold: agreement to 1e-9.
    from youbot_core import feedback_control, next_state
    from youbot_core.model import DEFAULT_JOINT_LIMITS, end_effector_pose
    from youbot_core.se3 import exp6

    q = np.array([0.3, -0.3, 0.2, 0.1, -0.2, -0.6, -1.4, 0.2, 0.0, 0.0, 0.0, 0.0])
    xd = end_effector_pose(q) @ exp6(np.array([0.05, -0.02, 0.03, 0.01, 0.02, -0.03]))
    xn = xd @ exp6(np.array([0.001, 0.0, -0.002, 0.003, 0.0, 0.001]))
    acc = np.full(6, 0.01)
    assert not b1_control_step.mr_drops_a_rotation(q, xd, xn)
    max_speed = np.array([4.0] * 5 + [20.0] * 4)
    fb = feedback_control(q, xd, xn, 2.0, 1.0, 0.01, acc, joint_limits=DEFAULT_JOINT_LIMITS)
    ours = next_state(q, fb.controls, 0.01, max_speed)
    theirs, controls = b1_control_step.mr_step(q, xd, xn, 2.0, 1.0, 0.01, acc, DEFAULT_JOINT_LIMITS, max_speed)
    np.testing.assert_allclose(fb.controls, controls, atol=1e-9, rtol=0)
    np.testing.assert_allclose(ours, theirs, atol=1e-9, rtol=0)


def test_graph_benchmark_b4_at_tiny_size_counts_every_message() -> None:
    import b4_recorder

    r = b4_recorder.run(quick=True)
    assert r["id"] == "B4" and r["lost"] == {}, r
    assert "overhead" in r
