"""The shipped cell.yaml through the whole graph (youbot-launch, real processes, a real bag): the cube
goes onto the raised platform, the lift lowers and releases after the robot has left, and the
recorded run equals the batch cell (youbot-sim) to 1e-9, analysed by youbot-analyze. In that run an operator
asks the lift to lower with the arm over the platform: refused, it changes nothing of the run."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from youbot_core.sim_config import shipped_config
from youbot_cell.cell_report import cell_signals
from youbot_cell.cell_sim import CellSetup, simulate_cell

from .cellgraph import run_cell_graph

ANALYZE = Path(sys.executable).with_name("youbot-analyze")


@pytest.fixture(scope="module")
def runs(tmp_path_factory) -> dict:
    """The shipped cell in the graph, with an operator who asks the lift to lower 3.5 s after the robot entered
    its zone (the arm over the platform): refused, so the run is the batch cell's, which has no operator."""
    from std_srvs.srv import Trigger

    from .cellgraph import Operator
    from .test_cell_graph_faults import after_entering

    base = tmp_path_factory.mktemp("cell")
    op = Operator(after_entering(3.5), [("/lift/lower", Trigger, Trigger.Request())])
    proc = run_cell_graph(shipped_config("cell"), base / "run", [op])
    analysis = subprocess.run([str(ANALYZE), str(base / "run" / "bag"), "--out", str(base / "an"), "--no-animation"],
                              capture_output=True, text=True, timeout=300, check=False)
    batch = simulate_cell(CellSetup.from_file(shipped_config("cell")))
    return {"proc": proc, "analysis": analysis, "out": base / "run", "an": base / "an", "batch": batch, "op": op}


def test_the_cell_graph_places_the_cube_on_the_raised_platform(runs) -> None:
    proc, analysis = runs["proc"], runs["analysis"]
    assert proc.returncode == 0, proc.stderr
    assert "cube PLACED" in proc.stdout
    assert analysis.returncode == 0, analysis.stderr
    summary = json.loads((runs["an"] / "summary.json").read_text())
    assert summary["success"] and summary["placed"] and summary["cell_violations"] == 0
    assert summary["cell"]["ended"] == "done" and summary["cell"]["lift_state"] == "UNCLAMPED"
    assert summary["cell"]["clamps_released"]
    result = json.loads((runs["out"] / "result.json").read_text())
    assert result["success"] and result["cube_final_height_m"] == pytest.approx(summary["cube_final_height_m"])
    assert (runs["an"] / "cell_timeline.png").is_file()


def test_the_cell_graph_equals_the_batch_cell_to_1e_9(runs) -> None:
    batch, an = runs["batch"], runs["an"]
    for name, ours in (("youbot_scene6.csv", batch.scene6_rows()), ("reference_scene8.csv", batch.reference_rows())):
        recorded = np.loadtxt(an / name, delimiter=",")
        assert recorded.shape == ours.shape, name
        assert np.max(np.abs(recorded - ours)) < 1e-9, name
    xerr = np.loadtxt(an / "xerr_ticks.csv", delimiter=",", skiprows=1)[:, 1:]
    assert xerr.shape == np.asarray(batch.trace.xerr).shape and np.max(np.abs(xerr - batch.trace.xerr)) < 1e-9
    recorded, ours = json.loads((an / "summary.json").read_text()), batch.summary()
    assert recorded["cell"] == ours["cell"]
    for key in ("steps", "grasped", "placed", "success", "limited_joint_ticks", "speed_saturations", "cell_violations"):
        assert recorded[key] == ours[key], key
    for key in ("cube_final_height_m", "cube_goal_position_error_m", "xerr_final_norm"):
        assert recorded[key] == pytest.approx(ours[key], abs=1e-9), key


def test_in_the_graph_the_lift_moves_only_with_the_robot_out_and_lowers_after_it_left(runs) -> None:
    """On the recorded physical truth (lift/ground_truth, the robot's ground truth and joint states)."""
    from .cellgraph import analyse

    summary, sig = analyse(runs["out"] / "bag")
    truth = cell_signals(sig.scene6[:, :12], sig.cell.truth, sig.cell.statuses, sig.cfg.cell)
    inside = truth.clearance_m <= 0
    ticks = np.arange(len(inside))
    entered, left = int(np.argmax(inside)), int(np.argmax(~inside & (ticks > np.argmax(inside))))
    assert not np.any((truth.coils.y1 | truth.coils.yn1) & inside)
    assert int(np.argmax(truth.coils.yn1)) > left > entered
    assert np.all(truth.clamped[entered:left])


def test_the_cell_bag_holds_the_cell_topics_one_message_per_tick(runs) -> None:
    from youbot_analysis.bag import read_bag

    bag = read_bag(runs["out"] / "bag")
    ticks = runs["batch"].result["ticks"]
    for topic in ("/cell/status", "/lift/cell_io", "/lift/ground_truth"):
        assert len(bag.topics.get(topic, [])) == ticks, topic
    assert [m.data for _, m in bag.topics["/cell/mode"]][:3] == ["retreat", "lift_busy", "locking"]


def test_a_slow_lift_makes_the_graphs_robot_wait_and_the_graph_still_equals_the_batch(tmp_path) -> None:
    from dataclasses import replace

    from .cellgraph import analyse, cell_params

    slow = {"supply_flow_m3_s": 8.0e-05}  # a fifth of the shipped pump flow
    proc = run_cell_graph(cell_params(tmp_path, lift=slow), tmp_path / "run")
    assert proc.returncode == 0, proc.stderr
    summary, _ = analyse(tmp_path / "run" / "bag")
    base = CellSetup.from_file(shipped_config("cell"))
    batch = simulate_cell(replace(base, lift=replace(base.lift, **slow)))
    assert summary["cell"]["waited_at_gate_s"] > 1.0 and summary["cell"] == batch.summary()["cell"]
    assert summary["success"] and summary["cell_violations"] == 0


def test_an_operator_lower_request_with_the_arm_over_the_platform_is_refused_and_the_run_goes_on(runs) -> None:
    """The module's run: the request is refused, and the run goes on to the batch's end (the tests above)."""
    from .cellgraph import analyse

    op, proc = runs["op"], runs["proc"]
    assert op.responses, proc.stderr
    assert not op.responses[0].success and "not clear of the lift zone" in op.responses[0].message
    assert proc.returncode == 0 and "cube PLACED" in proc.stdout
    summary, _ = analyse(runs["out"] / "bag")
    assert summary["cell_violations"] == 0 and summary["cell"]["ended"] == "done"


def test_the_animation_of_a_cell_run_draws_the_lift_zone_where_the_cell_puts_the_lift(runs, tmp_path) -> None:
    """The same frames with and without the cell's drawing: the zone's dotted circle (tab:red) is the difference."""
    from dataclasses import replace

    from PIL import Image

    from youbot_analysis.animation import render_animation

    from .cellgraph import analyse

    _, sig = analyse(runs["out"] / "bag")
    without = replace(sig, cfg=sig.cfg.override("cell", enabled=False))

    def red_pixels(path) -> int:
        frame = np.asarray(Image.open(path).convert("RGB"), dtype=int)
        return int(np.count_nonzero((abs(frame[..., 0] - 214) < 30) & (frame[..., 1] < 90) & (frame[..., 2] < 90)))

    cell_gif = render_animation(tmp_path / "cell.gif", sig, fps=0.5)
    plain_gif = render_animation(tmp_path / "plain.gif", without, fps=0.5)
    assert red_pixels(cell_gif) > red_pixels(plain_gif) + 200


def test_youbot_launch_refuses_a_task_that_does_not_fit_the_cell_before_any_node_starts(tmp_path) -> None:
    from .cellgraph import LAUNCH, cell_params

    bad = cell_params(tmp_path, cell={"lift_xy": [1.0, 0.0]})  # the lift moved onto the pick; the goal left behind
    proc = subprocess.run([str(LAUNCH), "--config", str(bad), "--out", str(tmp_path / "run")], capture_output=True,
                          text=True, timeout=120, check=False)
    assert proc.returncode == 2 and "task.cube_goal" in proc.stderr and "not on the lift's platform" in proc.stderr
    assert not (tmp_path / "run" / "bag").exists()
