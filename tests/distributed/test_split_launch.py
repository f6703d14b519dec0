"""A split launch on one host: node selection, the start-up wait and its message, the launch file's ``nodes``.

These need no namespaces: the selection and the waits are the launcher's own, and a side whose
other side never comes shows the start-up timeout on loopback (this worker's DDS domain).
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from youbot_core.sim_config import shipped_config
from youbot_bringup.graph import (CELL_TOPICS, LOCKSTEP, REALTIME, RECORDED_TOPICS, RECORDER, crossing_endpoints, description_nodes,
                                  graph_specs, select_nodes)
from tests.deploy.test_launch_file import ament_index, launch  # noqa: F401 - ament_index is a fixture

LAUNCH = Path(sys.executable).with_name("youbot-launch")


def run(*args: str, cwd: Path, timeout: float = 120) -> subprocess.CompletedProcess:
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    return subprocess.run([str(LAUNCH), *args], cwd=cwd, env=env, capture_output=True, text=True,
                          timeout=timeout, check=False)


@pytest.mark.parametrize("names, message", [
    ("plant,lift_node", "unknown node 'plant'; the graph's nodes are recorder, trajectory_node, odometry_node, "
                        "controller_node, lift_node, plant_node"),
    (" , ", "no node named in ' , '"),
])
def test_unknown_node_names_exit_2_naming_the_known_ones(tmp_path, names, message) -> None:
    proc = run("--nodes", names, "--out", str(tmp_path / "run"), cwd=tmp_path)
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("youbot-launch: error: ") and message in lines[0], proc.stderr


def test_a_node_the_launch_leaves_out_is_refused(tmp_path) -> None:
    proc = run("--no-lift", "--nodes", "plant_node,lift_node", "--out", str(tmp_path / "run"), cwd=tmp_path)
    assert proc.returncode == 2
    assert "this launch leaves out node 'lift_node'" in proc.stderr


def test_split_and_in_process_exclude_each_other(tmp_path) -> None:
    proc = run("--in-process", "--nodes", "plant_node", "--out", str(tmp_path / "run"), cwd=tmp_path)
    assert proc.returncode == 2 and "cannot be combined with --in-process" in proc.stderr


def test_robot_side_alone_times_out_naming_what_it_waits_for(tmp_path) -> None:
    """Only the robot side starts: it says what it waits for, then fails after --startup-timeout, no orphans."""
    proc = run("--nodes", "plant_node,lift_node", "--startup-timeout", "4", "--out", str(tmp_path / "run"),
               cwd=tmp_path)
    assert proc.returncode == 1, proc.stderr
    assert "this side runs lift_node, plant_node; the other side recorder, trajectory_node, odometry_node, " \
           "controller_node" in proc.stderr
    assert "start-up timed out after 4 s: still waiting for" in proc.stderr
    last = proc.stderr.strip().splitlines()[-1]
    # What is missing first: the recorder's subscriptions to what the plant publishes.
    assert "recorder's /clock subscription" in last, proc.stderr
    assert (tmp_path / "run" / "logs" / "plant_node.log").is_file()


def test_workstation_side_alone_times_out_waiting_for_the_plants_config(tmp_path) -> None:
    """The workstation with no robot: it waits for the plant's /task/config before starting anything."""
    proc = run("--nodes", "recorder,trajectory_node,odometry_node,controller_node", "--startup-timeout", "3",
               "--out", str(tmp_path / "run"), cwd=tmp_path)
    assert proc.returncode == 1, proc.stderr
    assert "still waiting for plant_node's /task/config" in proc.stderr
    assert not (tmp_path / "run" / "logs").exists()  # nothing was started


@pytest.mark.parametrize("cell", [False, True], ids=["robot", "workcell"])
def test_crossing_endpoints_of_the_two_sides_are_each_others_mirror(cell) -> None:
    """What the robot waits for from the workstation is what the workstation serves, and back; in a
    workcell (the cell node on the robot's side) the cell's status and the lift's scan cross too."""
    graph = graph_specs(cell=cell)
    robot = select_nodes("plant_node,lift_node" + (",cell_node" if cell else ""), graph)
    ws = [s for s in graph if s not in robot]
    for mode in (LOCKSTEP, REALTIME):
        mine = crossing_endpoints(robot, ws, mode)
        theirs = crossing_endpoints(ws, robot, mode)
        assert {e.node for e in mine} <= {s.name for s in ws}
        assert {e.node for e in theirs} <= {s.name for s in robot}
        # The controller's commands cross to the plant; the plant's states cross to the controller.
        assert any(e.node == "controller_node" and e.topic == "/arm/command" and e.kind == "publisher" for e in mine)
        assert any(e.node == "plant_node" and e.topic == "/joint_states" and e.kind == "publisher" for e in theirs)
        # Mirror: a topic crosses in one direction iff the other side sees it cross the same way.
        assert {e.topic for e in mine if e.kind == "publisher"} == {e.topic for e in theirs if e.kind == "subscription"}
        assert {e.topic for e in mine if e.kind == "subscription"} == {e.topic for e in theirs if e.kind == "publisher"}
        gated = {(e.node, e.topic) for e in mine if e.kind == "subscription" and e.topic == "/cell/status"}
        assert gated == ({("trajectory_node", "/cell/status"), ("controller_node", "/cell/status"),
                          ("recorder", "/cell/status")} if cell else set())
        assert any(e.node == "cell_node" and e.topic == "/cell/status" for e in theirs) is cell
    # The trajectory follows the plant's /clock in both modes; the lift, on the robot with the plant,
    # sends the workstation only what the recorder takes.
    recorded = {t for t, _ in (*RECORDED_TOPICS, *(CELL_TOPICS if cell else ()))}
    for mode in (LOCKSTEP, REALTIME):
        crossing = crossing_endpoints(ws, robot, mode)
        assert any(e.node == "plant_node" and e.topic == "/clock" for e in crossing)
        assert {e.topic for e in crossing if e.node == "lift_node"} <= recorded
        assert ("/lift/cell_io" in {e.topic for e in crossing if e.node == "lift_node"}) is cell  # for the recorder


# --- the ros2 launch file ----------------------------------------------------------------------

@pytest.mark.parametrize("names", ["plant_node,lift_node", "recorder,trajectory_node,odometry_node,controller_node"])
def test_launch_file_nodes_argument_starts_the_same_subset(tmp_path, monkeypatch, ament_index, names) -> None:
    out = tmp_path / "run"
    _, configs, actions = launch(monkeypatch, {"out": str(out), "nodes": names})
    assert configs["nodes"] == names
    chosen = [s.name for s in select_nodes(names, graph_specs())]
    # robot_state_publisher and the lift station's transform run beside the plant, on the robot's side.
    descriptions = [d.name for d in description_nodes()] if "plant_node" in chosen else []
    assert [a.name for a in actions] == chosen + descriptions
    for action in actions[:len(chosen)]:
        assert action.arguments == (["--out", str(out / "bag")] if action.name == RECORDER.name else [])


def test_launch_file_nodes_default_is_the_whole_graph(tmp_path, monkeypatch, ament_index) -> None:
    _, configs, actions = launch(monkeypatch, {"out": str(tmp_path / "run")})
    assert configs["nodes"] == ""
    assert [a.name for a in actions] == [s.name for s in graph_specs()] + [d.name for d in description_nodes()]


def test_launch_file_refuses_an_unknown_node(tmp_path, monkeypatch, ament_index) -> None:
    with pytest.raises(Exception, match=r"unknown node 'plant'; the graph's nodes are recorder, "):
        launch(monkeypatch, {"out": str(tmp_path / "run"), "nodes": "plant"})


def test_workstation_refuses_a_plant_with_other_parameters(tmp_path) -> None:
    """Both sides on loopback, different params files: the workstation names the difference and exits 2."""
    doc = yaml.safe_load(shipped_config("default").read_text(encoding="utf-8"))
    doc["/**"]["ros__parameters"]["control"]["kp"] = 3.5
    other = tmp_path / "other.yaml"
    other.write_text(yaml.safe_dump(doc, sort_keys=False), encoding="utf-8")
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    robot = subprocess.Popen([str(LAUNCH), "--nodes", "plant_node,lift_node", "--startup-timeout", "60",
                              "--out", str(tmp_path / "robot")], cwd=tmp_path, env=env,
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        ws = run("--config", str(other), "--nodes", "recorder,trajectory_node,odometry_node,controller_node",
                 "--out", str(tmp_path / "ws"), cwd=tmp_path)
    finally:
        robot.send_signal(signal.SIGINT)
        robot.wait(60)
    assert ws.returncode == 2, ws.stderr
    assert "the plant on the other side runs other parameters (control.kp = 3.5 here, " in ws.stderr
    assert "both sides must take the same params file" in ws.stderr
    assert not (tmp_path / "ws" / "logs").exists()  # nothing was started


@pytest.mark.parametrize("module", ["graph", "peers", "launcher"])
def test_the_worked_examples_in_the_split_launch_docstrings_hold(module) -> None:
    """The doctests of the split-launch modules (outside pytest's testpaths)."""
    import doctest
    import importlib

    result = doctest.testmod(importlib.import_module(f"youbot_bringup.{module}"))
    assert result.failed == 0 and (result.attempted > 0 or module == "launcher")


def test_a_launch_writes_its_fast_dds_profile_and_leaves_the_users_alone(tmp_path) -> None:
    from youbot_ros.dds import HEARTBEAT_PERIOD_S, PROFILE_VARIABLES, default_profile_path, use_profile

    env: dict[str, str] = {}
    path = use_profile(tmp_path, env)
    assert path == (tmp_path / "fastdds.xml").resolve() and all(env[v] == str(path) for v in PROFILE_VARIABLES)
    text = path.read_text(encoding="utf-8")
    assert 'is_default_profile="true"' in text and f"<nanosec>{round(HEARTBEAT_PERIOD_S * 1e9)}</nanosec>" in text
    mine = {"FASTRTPS_DEFAULT_PROFILES_FILE": "/etc/my_profile.xml"}
    assert use_profile(tmp_path / "other", mine) is None and mine == {"FASTRTPS_DEFAULT_PROFILES_FILE": "/etc/my_profile.xml"}
    # Our own default (every process of ours points at it, the tests' too) is replaced by the run's copy.
    ours = {v: str(default_profile_path()) for v in PROFILE_VARIABLES}
    assert use_profile(tmp_path, ours) == path and all(ours[v] == str(path) for v in PROFILE_VARIABLES)


def test_every_process_of_ours_takes_the_default_profile_unless_the_user_has_one(tmp_path) -> None:
    """youbot_ros.dds.ensure_profile: what every node's main, the recorder, bag play and youbot-replay call before
    rclpy.init."""
    from youbot_ros.dds import PROFILE_VARIABLES, default_profile_path, ensure_profile, profile_xml

    env: dict[str, str] = {}
    path = ensure_profile(env)
    assert path == default_profile_path() and path.read_text(encoding="utf-8") == profile_xml()
    assert env == {v: str(path) for v in PROFILE_VARIABLES}
    assert ensure_profile(env) == path  # again: the same file, left as it is
    run_copy = {v: str(tmp_path / "fastdds.xml") for v in PROFILE_VARIABLES}  # a launcher's run (or the user's own)
    assert ensure_profile(run_copy) is None and run_copy == {v: str(tmp_path / "fastdds.xml") for v in PROFILE_VARIABLES}
    mine = {"FASTDDS_DEFAULT_PROFILES_FILE": "/etc/my_profile.xml"}
    assert ensure_profile(mine) is None and mine == {"FASTDDS_DEFAULT_PROFILES_FILE": "/etc/my_profile.xml"}
    # ROS's home (ROS_HOME, else ~/.ros) holds it; one that cannot be written leaves Fast DDS' defaults.
    home = {"ROS_HOME": str(tmp_path / "ros")}
    assert ensure_profile(home) == tmp_path / "ros" / default_profile_path(home).name
    (tmp_path / "file").write_text("not a directory", encoding="utf-8")
    unwritable = {"ROS_HOME": str(tmp_path / "file" / "ros")}
    assert ensure_profile(unwritable) is None and unwritable == {"ROS_HOME": str(tmp_path / "file" / "ros")}
    import youbot_ros.main

    assert "ensure_profile()" in __import__("inspect").getsource(youbot_ros.main.run_node)


def test_a_split_workcell_launch_places_the_cube_and_its_cell_run_equals_the_batch(tmp_path) -> None:
    """The cell's plant publishes its task with the goal on the platform; the workstation compares like
    with like (cell_plan.as_run), so a split cell starts, and its run is the batch cell's."""
    from youbot_cell.cell_sim import CellSetup, simulate_cell

    from tests.youbot_cell.cellgraph import analyse

    config = shipped_config("cell")
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    robot = subprocess.Popen([str(LAUNCH), "--config", str(config), "--nodes", "plant_node,lift_node,cell_node",
                              "--out", str(tmp_path / "robot")], cwd=tmp_path, env=env,
                             stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        ws = run("--config", str(config), "--nodes", "recorder,trajectory_node,odometry_node,controller_node",
                 "--out", str(tmp_path / "ws"), cwd=tmp_path, timeout=300)
    finally:
        if robot.poll() is None:
            try:
                robot.wait(60)
            except subprocess.TimeoutExpired:
                robot.send_signal(signal.SIGINT)
        robot_out = robot.communicate(timeout=60)[0]
    assert ws.returncode == 0 and robot.returncode == 0, (ws.stderr, robot_out)
    assert "cube PLACED" in ws.stdout + ws.stderr and "cube PLACED" in robot_out
    summary, _ = analyse(tmp_path / "ws" / "bag")
    assert summary["cell"] == simulate_cell(CellSetup.from_file(config)).summary()["cell"]
    assert summary["success"] and summary["cell_violations"] == 0
