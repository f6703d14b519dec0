"""The whole graph in one process, on a short task, recorded to MCAP and compared with the batch run.

The task is the default one with the cube close to the robot and a faster reference
(about 5 s of sim time, 512 ticks), so the run takes a few seconds of wall time. The
params file goes through the launcher's own ``write_params``, so the nodes get exactly
what ``youbot-launch --in-process`` would give them.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import pytest
import yaml

import rclpy  # noqa: E402,F401 - tests.required checks it imports

from youbot_bringup.graph import LOCKSTEP, NODES, ROBOT_TOPICS  # noqa: E402
from youbot_core.cli_args import ExitCode
from youbot_bringup.inprocess import run_graph  # noqa: E402
from youbot_bringup.launcher import write_params  # noqa: E402
from youbot_core.sim_config import SimConfig, shipped_config  # noqa: E402
from youbot_core.simulate import simulate  # noqa: E402
from youbot_ros import topics  # noqa: E402
from youbot_ros.convert import tick_to_ns  # noqa: E402

from .bags import READERS, recorded_trajectory, recorded_xerr, stamp_ns  # noqa: E402

ROBOT_NODES = [n for n in NODES if n.name != "lift_node"]
STATE_TOPICS = ("/clock", "/joint_states", "/ground_truth/odom", "/cube/pose", "/odom")
COMMAND_TOPICS = ("/reference/current", "/arm/command", "/cmd_vel", "/ee_error")
ONCE_TOPICS = ("/reference/plan", "/reference/path", "/plant/result", "/task/config")
TOL = 1e-9


def short_task_config(path: Path) -> Path:
    """default.yaml with the cube 0.6 m ahead, a 0.25 m move and a faster reference; no lift section."""
    doc = yaml.safe_load(shipped_config("default").read_text(encoding="utf-8"))
    doc.pop("lift_node")
    p = doc["/**"]["ros__parameters"]
    p["task"].update(cube_initial=[0.6, 0.0, 0.0], cube_goal=[0.6, -0.25, 0.0])
    p["trajectory"].update(max_linear_speed=0.8, max_angular_speed=2.5, gripper_time=0.625, min_segment_time=0.4)
    p["control"]["kp"] = 5.0  # converges inside the shorter first segment
    path.write_text(yaml.safe_dump(doc, sort_keys=False), encoding="utf-8")
    return path


@pytest.fixture(scope="module")
def graph_run(tmp_path_factory) -> dict:
    out = tmp_path_factory.mktemp("inprocess")
    config = short_task_config(out / "short.yaml")
    result_file = out / "result.json"
    params = write_params(config, out, k=None, mode=LOCKSTEP, result_file=result_file, nodes=ROBOT_NODES)
    code = run_graph(params, out / "bag", ROBOT_NODES, timeout_s=120.0, domain_id=int(os.environ["ROS_DOMAIN_ID"]))
    batch = simulate(SimConfig.from_file(config))
    return {"code": code, "bag": out / "bag", "batch": batch,
            "result": json.loads(result_file.read_text(encoding="utf-8")) if result_file.is_file() else None}


@pytest.fixture(scope="module", params=sorted(READERS))
def bag(request, graph_run) -> tuple:
    """(messages per topic, counts from the bag's own index), by each reader."""
    return READERS[request.param](graph_run["bag"])


def test_the_short_task_is_short_and_the_run_finishes_with_the_cube_placed(graph_run) -> None:
    assert graph_run["code"] == ExitCode.OK
    n = len(graph_run["batch"].plan.rows)
    assert 300 < n < 800
    result = graph_run["result"]
    assert result["ticks"] == n and result["placed"] and result["success"]
    assert result["success"] == graph_run["batch"].summary()["success"]
    assert (graph_run["bag"] / "metadata.yaml").is_file()


def test_message_counts_are_n_per_state_topic_n_minus_1_per_command_topic_and_1_plan(graph_run, bag) -> None:
    msgs, counts = bag
    n = len(graph_run["batch"].plan.rows)
    expected = {**{t: n for t in STATE_TOPICS}, **{t: n - 1 for t in COMMAND_TOPICS}, **{t: 1 for t in ONCE_TOPICS}}
    got = {t: len(msgs.get(t, [])) for t in expected}
    assert got == expected
    assert {t: counts.get(t, 0) for t in expected} == expected  # the index agrees with the data
    # Beyond the recorded topics, only the scene the recorder adds at close (tests/youbot_description checks it).
    assert set(msgs) <= {t for t, _ in ROBOT_TOPICS} | {t.path for t in topics.SCENE_TOPICS}


def test_state_messages_are_stamped_t_k_and_logged_at_their_stamp(graph_run, bag) -> None:
    msgs, _ = bag
    k = graph_run["batch"].plan.k
    n = len(graph_run["batch"].plan.rows)
    for topic in STATE_TOPICS:
        assert [stamp_ns(m) for _, m in msgs[topic]] == [tick_to_ns(i, k) for i in range(n)], topic
        assert [t for t, _ in msgs[topic]] == [stamp_ns(m) for _, m in msgs[topic]], topic
    for topic in ("/reference/current", "/arm/command", "/cmd_vel", "/ee_error"):
        assert [stamp_ns(m) for _, m in msgs[topic]] == [tick_to_ns(i, k) for i in range(n - 1)], topic


def test_joint_and_chassis_trajectory_equals_the_batch_simulation(graph_run, bag) -> None:
    msgs, _ = bag
    batch = graph_run["batch"]
    np.testing.assert_allclose(recorded_trajectory(msgs), batch.scene6_rows, rtol=0, atol=TOL)
    np.testing.assert_allclose(recorded_xerr(msgs), batch.xerr, rtol=0, atol=TOL)


def test_the_recorded_plan_is_the_batch_reference(graph_run, bag) -> None:
    msgs, _ = bag
    ((_, plan),) = msgs["/reference/plan"]
    rows = np.array([list(p.positions) for p in plan.points])
    np.testing.assert_array_equal(rows, graph_run["batch"].plan.rows)


def test_analysis_of_the_recorded_bag_equals_the_batch_run(graph_run, tmp_path) -> None:
    """youbot-analyze on the real recorded bag gives youbot-sim's summary.json and CSVs (1e-9)."""
    assert_analysis_equals_batch(graph_run["bag"], graph_run["batch"], tmp_path)


def assert_analysis_equals_batch(bag: Path, batch, tmp_path: Path) -> dict:
    """youbot-analyze of ``bag``: its summary and CSVs equal youbot-sim's of ``batch`` (1e-9); the summary."""
    from youbot_analysis.cli import analyze
    from youbot_core.outputs import write_deliverables

    summary, paths = analyze(bag, tmp_path / "analysis")
    expected = batch.summary()
    sim_paths = write_deliverables(tmp_path / "sim", batch.scene6_rows, batch.plan.rows, batch.plan.dt, batch.xerr,
                                   batch.plan.segment_starts_s, expected)
    assert set(summary) >= set(expected)
    for key, value in expected.items():
        got = summary[key]
        if isinstance(value, float) or (isinstance(value, list) and value and isinstance(value[0], float)):
            np.testing.assert_allclose(got, value, rtol=0, atol=TOL, err_msg=key)
        else:
            assert got == value, key
    for name in ("youbot_scene6.csv", "reference_scene8.csv", "xerr.csv", "xerr_ticks.csv"):
        skip = 1 if name == "xerr_ticks.csv" else 0
        got = np.loadtxt(paths[name], delimiter=",", skiprows=skip)
        want = np.loadtxt(sim_paths[name], delimiter=",", skiprows=skip)
        assert got.shape == want.shape, name
        np.testing.assert_allclose(got, want, rtol=0, atol=TOL, err_msg=name)
    return summary


def run_variant(tmp_path: Path, **groups: dict) -> tuple[int, dict, object]:
    """The short task with ``groups`` (params group -> values) changed, through the in-process graph and
    youbot-sim: (the graph's exit code, its /plant/result, the batch run)."""
    config = short_task_config(tmp_path / "variant.yaml")
    doc = yaml.safe_load(config.read_text(encoding="utf-8"))
    for group, values in groups.items():
        doc["/**"]["ros__parameters"][group].update(values)
    config.write_text(yaml.safe_dump(doc, sort_keys=False), encoding="utf-8")
    result_file = tmp_path / "result.json"
    params = write_params(config, tmp_path, k=None, mode=LOCKSTEP, result_file=result_file, nodes=ROBOT_NODES)
    code = run_graph(params, tmp_path / "bag", ROBOT_NODES, timeout_s=120.0, domain_id=int(os.environ["ROS_DOMAIN_ID"]))
    result = json.loads(result_file.read_text(encoding="utf-8")) if result_file.is_file() else {}
    return code, result, simulate(SimConfig.from_file(config))


def test_a_chassis_turning_past_pi_is_analysed_with_youbot_sims_phi(tmp_path) -> None:
    """A task behind the robot: the chassis turns from 2.5 rad past π. The bag's quaternions give φ in
    (−π, π]; the analysis makes it continuous again, so its scene-6 CSV equals youbot-sim's (it was off
    by 2π from the crossing on)."""
    code, result, batch = run_variant(tmp_path, task={
        "cube_initial": [-0.7, 0.5, 2.0], "cube_goal": [-0.4, 0.9, -2.5],
        "initial_config": [2.5, -0.3, 0.3, 0.0, -0.2, -0.6, -1.4, 0.0]})
    assert code == ExitCode.OK and result["ticks"] == len(batch.scene6_rows)
    assert batch.scene6_rows[:, 0].max() > np.pi  # the crossing happens
    assert_analysis_equals_batch(tmp_path / "bag", batch, tmp_path)


def test_a_run_that_safe_stops_is_analysed_with_its_safe_stop(tmp_path, capfd) -> None:
    """The textbook integral with Ki = 6 on the short task overshoots the grasp: the gripper closes on
    nothing and the plant latches a safe stop. The analysis's summary says so, as youbot-sim's does
    (it left ``safe_stop`` out), and youbot-analyze prints it under its verdict."""
    from youbot_analysis.cli import main as analyze_main

    code, result, batch = run_variant(tmp_path, control={"ki": 6.0, "anti_windup": "none"})
    assert code == ExitCode.OK
    assert result["safe_stop"].startswith("grasp missed") and batch.summary()["safe_stop"] == result["safe_stop"]
    summary = assert_analysis_equals_batch(tmp_path / "bag", batch, tmp_path)
    assert summary["safe_stop"] == result["safe_stop"]
    capfd.readouterr()
    assert analyze_main([str(tmp_path / "bag"), "--out", str(tmp_path / "cli"), "--no-animation"]) == 0  # analysed
    lines = capfd.readouterr().out.splitlines()
    assert lines[0].startswith("youbot-analyze: FAILED")
    assert lines[1] == f"youbot-analyze: the robot latched a safe stop: {result['safe_stop']}"


def test_an_aggressive_law_far_off_saturates_in_the_graph_exactly_as_in_the_batch(tmp_path) -> None:
    """Kp = 10 from a start far off the reference: the shipped law's first command asks for more than
    10x the wheel limit. The plant clips it as youbot-sim's NextState does (before, it refused such a
    command as absurd, latched a safe stop after ten, and the graph failed where the batch placed the
    cube). The run, its saturated ticks and the analysis equal the batch's."""
    from youbot_core.control import ControlLaw
    from youbot_core.se3 import row_to_se3
    from youbot_core.servo import control_step

    code, result, batch = run_variant(tmp_path, control={"kp": 10.0},
                                      task={"initial_config": [1.0, -0.8, 0.6, 0.0, -0.2, -0.6, -1.4, 0.0]})
    cfg = batch.config
    first = control_step(ControlLaw.from_config(cfg.control, cfg.plant), cfg.task.initial_robot_config(),
                         row_to_se3(batch.plan.rows[0]), row_to_se3(batch.plan.rows[1]), np.zeros(6)).controls
    assert np.max(np.abs(first) / cfg.plant.max_speed) > 10
    assert batch.summary()["success"] and batch.saturated.sum() > 50
    assert code == ExitCode.OK
    assert result["placed"] and "safe_stop" not in result
    msgs, _ = READERS["mcap"](tmp_path / "bag")
    np.testing.assert_allclose(recorded_trajectory(msgs), batch.scene6_rows, rtol=0, atol=TOL)
    summary = assert_analysis_equals_batch(tmp_path / "bag", batch, tmp_path)
    assert summary["speed_saturations"] == int(batch.saturated.sum())


def test_a_reference_out_of_the_arms_reach_is_tracked_in_the_graph_as_in_the_batch(tmp_path) -> None:
    """A far task: the standoff segment's screw path rises above the arm's reach between its key poses.
    youbot-sim tracks those rows and places the cube; the graph's controller refused them as
    unreachable, held the robot, and the grasp missed. Now it tracks them too: the graph equals the batch."""
    code, result, batch = run_variant(tmp_path, task={"cube_initial": [2.5, 1.5, 0.5], "cube_goal": [-2.0, -1.0, 1.0]})
    assert batch.config.reach_warning() is not None  # the plan does leave the reach
    assert code == ExitCode.OK and result["success"] and batch.summary()["success"]
    assert_analysis_equals_batch(tmp_path / "bag", batch, tmp_path)


def test_the_shipped_newtask_runs_in_the_graph_as_in_the_batch(tmp_path) -> None:
    """newtask.yaml's standoff screw rises 9 mm above the arm's reach on 146 rows. The graph's
    controller used to refuse those rows and hold: the cube was still placed, but the run parted from
    youbot-sim's (the chassis by decimetres). Now the whole run equals the batch."""
    config = shipped_config("newtask")
    batch = simulate(SimConfig.from_file(config))
    assert batch.config.reach_warning() is not None
    result_file = tmp_path / "result.json"
    params = write_params(config, tmp_path, k=None, mode=LOCKSTEP, result_file=result_file, nodes=ROBOT_NODES)
    code = run_graph(params, tmp_path / "bag", ROBOT_NODES, timeout_s=300.0, domain_id=int(os.environ["ROS_DOMAIN_ID"]))
    assert code == ExitCode.OK and json.loads(result_file.read_text(encoding="utf-8"))["success"]
    assert_analysis_equals_batch(tmp_path / "bag", batch, tmp_path)


@pytest.mark.parametrize("executor", ["per-node", "multi"])
def test_on_an_executor_thread_per_node_or_a_multi_threaded_executor_the_graph_still_equals_the_batch(
        tmp_path, monkeypatch, executor: str) -> None:
    """YOUBOT_EXECUTOR's in-process options (B3 measures them): threads change who runs a callback when,
    never what a lockstep tick computes; every state topic has its n ticks, and the run is the batch's."""
    monkeypatch.setenv("YOUBOT_EXECUTOR", executor)
    config = short_task_config(tmp_path / "short.yaml")
    params = write_params(config, tmp_path, k=None, mode=LOCKSTEP, result_file=tmp_path / "result.json",
                          nodes=ROBOT_NODES)
    code = run_graph(params, tmp_path / "bag", ROBOT_NODES, timeout_s=180.0, domain_id=int(os.environ["ROS_DOMAIN_ID"]))
    assert code == ExitCode.OK
    batch = simulate(SimConfig.from_file(config))
    msgs, _ = READERS["anyreader"](tmp_path / "bag")
    n = len(batch.plan.rows)
    assert {t: len(msgs[t]) for t in STATE_TOPICS} == dict.fromkeys(STATE_TOPICS, n)
    np.testing.assert_allclose(recorded_trajectory(msgs), batch.scene6_rows, rtol=0, atol=TOL)
    np.testing.assert_allclose(recorded_xerr(msgs), batch.xerr, rtol=0, atol=TOL)
