"""Replay and playback on one recorded run of the short task (512 ticks, the graph in one process).

- ``youbot-replay``: the trajectory node and a user's own executable standing in for the
  controller replay identically; a node refusing its parameters exits 2 (a changed K_p is
  tested on the default run, test_default_run.py, where the README shows it).
- ``youbot-bag-play --clock`` into the recorder gives a bag that ``youbot-analyze --compare``
  calls identical to the original; a window, a topic selection, the latched head of a window,
  the recorded QoS, ``--loop`` and Ctrl-C / SIGTERM are checked with a subscriber in this process;
  ``--wait-for-subscribers`` bare and with a named topic on a tiny bag holding a user's own topic.
"""

from __future__ import annotations

import re
import signal
from pathlib import Path

import pytest
from rclpy.qos import DurabilityPolicy, ReliabilityPolicy

from youbot_bag.bag_play import read_raw, type_installed, unplayable
from youbot_bag.cdr import header_stamp_ns
from youbot_ros import qos, topics

from ..youbot_bringup.bags import read_anyreader
from ..reliability.runs import short_run
from .replay_helpers import (GUARD_S, USER_TOPIC, aligned, cli, interrupt, one_line_error, record_with_sim_time, start,
                      wait_for_line, write_tiny_bag)

TOL = 1e-9


@pytest.fixture(scope="module")
def run(tmp_path_factory) -> dict:
    base = tmp_path_factory.mktemp("short")
    result = short_run(base / "run")
    assert result["code"] == 0 and result["result"]["success"]
    return {**result, "base": base, "raw": read_raw(result["bag"])}


# --- youbot-replay ------------------------------------------------------------------------------
def test_your_own_copy_of_the_controller_replays_as_controller_node(run, tmp_path) -> None:
    """The README's workflow: copy controller_node.py, change its law, replay it with --as controller_node.

    The copy here is unchanged, so it must be identical; the README's instruction (change the
    ``fb = self.controller.step(...)`` line) must still point at a line of the file.
    """
    import youbot_control.controller_node as shipped

    source = Path(shipped.__file__).read_text(encoding="utf-8")
    assert source.count("fb = self.controller.step(") == 1 and 'if __name__ == "__main__":' in source
    mine = tmp_path / "my_controller.py"
    mine.write_text(source, encoding="utf-8")
    proc = cli("youbot-replay", run["bag"], "--node", mine, "--as", "controller_node", "--out", tmp_path / "mine")
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert f"youbot-replay: controller_node: {mine.resolve()};" in proc.stdout
    assert "IDENTICAL to the recording" in proc.stdout


def test_a_node_refusing_its_parameters_makes_the_replay_exit_2_with_its_message(run, tmp_path) -> None:
    params = tmp_path / "bad.yaml"
    params.write_text("/**:\n  ros__parameters:\n    control:\n      kp: -1.0\n", encoding="utf-8")
    proc = cli("youbot-replay", run["bag"], "--node", "controller_node", "--params", params, "--out", tmp_path / "bad")
    line = one_line_error(proc, "youbot-replay")
    assert "refused to start" in line and "control.kp" in line and ">= 0" in line


SILENT_NODE = """\
import sys

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node

rclpy.init(args=sys.argv)
node = Node("silent")  # subscribes to /clock only (use_sim_time), publishes nothing
try:
    rclpy.spin(node)
except (KeyboardInterrupt, ExternalShutdownException):
    pass
"""


def test_a_node_without_the_graph_nodes_topics_is_replayed_with_what_it_has_and_reported_different(
        run, tmp_path) -> None:
    """A stand-in that never creates the controller's inputs and outputs: the replay waits
    (``--settle`` of no change: 3 s here, replay.INCOMPLETE_S = 20 s by default), says which topics are
    missing, feeds /clock, and calls every output different (recorded messages, none replayed)."""
    from youbot_bringup.replay import graph_outputs

    node = tmp_path / "silent.py"
    node.write_text(SILENT_NODE, encoding="utf-8")
    proc = cli("youbot-replay", run["bag"], "--node", node, "--as", "controller_node", "--out", tmp_path / "silent",
               "--settle", 3)
    assert proc.returncode == 1, proc.stdout + proc.stderr
    assert "youbot-replay: note: controller_node never created /arm/command, /cmd_vel, /diagnostics, /ee_error, " \
           "/joint_states, /odom, /reference/current" in proc.stdout
    assert "inputs /clock; outputs /arm/command, /cmd_vel, /diagnostics, /ee_error" in proc.stdout
    for topic in sorted(graph_outputs("controller_node")):
        assert re.search(rf"^{re.escape(topic)}\s+\(messages\).*different\s+\(message counts differ: 0 vs \d+\)$",
                         proc.stdout, re.M), (topic, proc.stdout)


# --- youbot-bag-play --------------------------------------------------------------------------
def test_bag_play_with_clock_into_the_recorder_gives_a_bag_compare_calls_identical(run, tmp_path) -> None:
    recorder = record_with_sim_time(tmp_path / "again")
    try:
        proc = cli("youbot-bag-play", run["bag"], "--clock", "--rate", 2, "--wait-for-subscribers")
    finally:
        code, out, err = interrupt(recorder)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert code == 0, err
    # The recorder stores every topic's QoS (offered_qos_profiles), the scene's too: the registry fills in nothing.
    assert "(QoS from the bag)" in proc.stdout
    raw = run["raw"]
    skipped = set(unplayable(raw))
    assert skipped == ({"/tf", "/tf_static"} if not type_installed("tf2_msgs/msg/TFMessage") else set())
    # The recorder subscribes to the graph's topics, not to the scene's: the player waits for the former only.
    scene = sorted({t.path for t in topics.SCENE_TOPICS} & set(raw.channels) - skipped)
    assert {"/robot_description", "/scene/markers"} <= set(scene)
    assert f"not waiting for subscribers on {', '.join(scene)}\n" in proc.stdout
    compare = cli("youbot-analyze", "--compare", run["bag"], tmp_path / "again")
    assert compare.returncode == 0, compare.stdout
    assert "overall: identical" in compare.stdout
    # Every message went out but those of the bag's own /clock (the player's replaces it) and of the types
    # not installed here (tf2_msgs: /tf, /tf_static, named on stderr).
    if skipped:  # pip's ROS; a Jazzy install has tf2_msgs and plays them
        (line,) = [ln for ln in proc.stderr.splitlines() if "not playing" in ln]  # one line, naming the way out
        assert "not playing /tf, /tf_static over DDS: tf2_msgs/msg/TFMessage not installed here" in line
        assert "--foxglove would serve them" in line
    played = [m for m in raw.messages if m.topic != "/clock" and m.topic not in skipped]
    assert f"played {len(played)} messages" in proc.stdout


@pytest.fixture
def listener(ros_context, executor, spin_until):
    """A node in this process with raw subscriptions: topic -> the CDR it received, in order."""
    import rclpy
    from youbot_bag.recorder import message_class

    node = rclpy.create_node("listener", context=ros_context)
    executor.add_node(node)
    got: dict[str, list[bytes]] = {}

    def subscribe(topic: str, msgtype: str, profile=qos.STREAM) -> None:
        got.setdefault(topic, [])
        node.create_subscription(message_class(msgtype), topic, got[topic].append, profile, raw=True)

    return {"node": node, "got": got, "subscribe": subscribe, "spin_until": spin_until}


def test_a_window_of_two_topics_plays_its_messages_unchanged_with_the_latched_plan_first(run, listener) -> None:
    raw = run["raw"]
    listener["subscribe"]("/odom", "nav_msgs/msg/Odometry")
    listener["subscribe"]("/reference/plan", "trajectory_msgs/msg/JointTrajectory", qos.LATCHED)
    proc = start("youbot-bag-play", run["bag"], "--topics", "odom", "/reference/plan", "--start", 1.0,
                 "--duration", 0.5, "--rate", 5, "--wait-for-subscribers")
    begin, end = raw.start_ns + 1_000_000_000, raw.start_ns + 1_500_000_000
    want = [m.data for m in raw.messages if m.topic == "/odom" and begin <= m.time_ns < end]
    assert len(want) == 50  # ticks of 10 ms in half a second
    got = listener["got"]
    assert listener["spin_until"](lambda: len(got["/odom"]) >= 50 and got["/reference/plan"], timeout_s=60)
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 0, err
    assert [aligned(r) for r in got["/odom"]] == [aligned(r) for r in want]  # the recorded CDR, byte for byte, in order
    # The plan was recorded at t = 0, before the window: a late joiner of the live graph had it.
    assert [aligned(r) for r in got["/reference/plan"]] == \
        [aligned(m.data) for m in raw.messages if m.topic == "/reference/plan"]
    assert "playing 51 messages on 2 topics" in out


def test_the_recorded_qos_is_restored_a_late_subscriber_gets_the_latched_config_and_ctrl_c_stops(
        run, listener) -> None:
    """``--loop``: the player is still playing when the late subscriber joins and when SIGINT comes, however
    slow the machine (a single pass of the 5 s bag ended before the signal on a loaded CI run, exit 0)."""
    listener["subscribe"]("/odom", "nav_msgs/msg/Odometry")
    proc = start("youbot-bag-play", run["bag"], "--topics", "/task/config", "/odom", "--loop")
    wait_for_line(proc, "playing")
    got, node = listener["got"], listener["node"]
    try:
        assert listener["spin_until"](lambda: len(got["/odom"]) >= 20, timeout_s=60)

        def players(topic: str) -> list:
            return [i for i in node.get_publishers_info_by_topic(topic) if i.node_name == "bag_player"]

        # A writer's data can arrive before its node's name does (ROS sends the node-to-participant map on a
        # topic of its own, ros_discovery_info); on a loaded machine the name lags, so wait for it.
        assert listener["spin_until"](lambda: all(players(t) for t in ("/task/config", "/odom")), timeout_s=30)
        for topic in ("/task/config", "/odom"):
            (player,) = players(topic)
            assert player.qos_profile.reliability == ReliabilityPolicy.RELIABLE
            assert player.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL
        # Subscribed only now, after the config went out, as the graph's late joiners do: reliable and
        # transient-local, which DDS matches only with a reliable, transient-local writer (a volatile one
        # would never deliver to it), and which gets the writer's history, the config.
        listener["subscribe"]("/task/config", "std_msgs/msg/String", qos.LATCHED)
        assert listener["spin_until"](lambda: got["/task/config"], timeout_s=30)
        (want,) = [m.data for m in run["raw"].messages if m.topic == "/task/config"]
        assert {aligned(r) for r in got["/task/config"]} == {aligned(want)}  # each pass sends it again
    finally:
        code, out, err = interrupt(proc, signal.SIGINT, listener["spin_until"])
    assert code == 130 and "Traceback" not in err, err
    assert "youbot-bag-play: stopped by SIGINT after" in out


def test_loop_plays_the_window_again_until_sigterm(run, listener) -> None:
    listener["subscribe"]("/odom", "nav_msgs/msg/Odometry")
    proc = start("youbot-bag-play", run["bag"], "--topics", "/odom", "--duration", 0.1, "--loop", "--rate", 2,
                 "--wait-for-subscribers")
    got = listener["got"]
    first = [m.data for m in run["raw"].messages if m.topic == "/odom"][:10]  # ticks 0..9
    try:
        assert listener["spin_until"](lambda: len(got["/odom"]) >= 30, timeout_s=60)
    finally:
        code, out, err = interrupt(proc, signal.SIGTERM, listener["spin_until"])
    assert code == 130 and "Traceback" not in err, err
    assert "stopped by SIGTERM" in out
    assert got["/odom"][:30] == first * 3
    assert [header_stamp_ns(r) for r in got["/odom"][9:11]] == [90_000_000, 0]  # the clock of the bag goes back


def test_wait_for_subscribers_does_not_wait_for_a_topic_nobody_in_the_graph_subscribes_to(listener, tmp_path) -> None:
    """A user's bag with a topic of their own (not in the registry): the bare flag waits for the graph's
    topics only, so a graph-side listener starts the playback (it waited forever on such a topic before)."""
    bag = write_tiny_bag(tmp_path / "user", user_topic=True)
    for topic, msgtype in (("/clock", "rosgraph_msgs/msg/Clock"), ("/cube/pose", "geometry_msgs/msg/PoseStamped")):
        listener["subscribe"](topic, msgtype)
    listener["subscribe"]("/task/config", "std_msgs/msg/String", qos.LATCHED)
    proc = start("youbot-bag-play", bag, "--wait-for-subscribers")
    got = listener["got"]
    assert listener["spin_until"](lambda: len(got["/cube/pose"]) >= 20, timeout_s=60)
    out, err = proc.communicate(timeout=GUARD_S)
    assert proc.returncode == 0, err
    assert f"not waiting for subscribers on {USER_TOPIC}\n" in out
    assert "played 61 messages" in out  # 20 ticks of /clock, /cube/pose and the user's topic, and the config


def test_wait_for_subscribers_on_a_named_topic_holds_playback_until_it_has_one(listener, tmp_path) -> None:
    bag = write_tiny_bag(tmp_path / "user", user_topic=True)
    proc = start("youbot-bag-play", bag, "--wait-for-subscribers", USER_TOPIC)
    assert wait_for_line(proc, "not waiting for subscribers on").strip().endswith("/clock, /cube/pose, /task/config")
    assert wait_for_line(proc, "waiting for subscribers on").strip().endswith(f"on {USER_TOPIC}")
    assert proc.poll() is None  # held: nobody listens on the user's topic yet
    listener["subscribe"](USER_TOPIC, "std_msgs/msg/String")
    got = listener["got"][USER_TOPIC]
    assert listener["spin_until"](lambda: len(got) >= 20, timeout_s=60)
    out, err = proc.communicate(timeout=GUARD_S)
    assert proc.returncode == 0, err
    assert [aligned(r) for r in got] == [aligned(m.data) for m in read_raw(bag).messages if m.topic == USER_TOPIC]


def test_trajectory_node_replay_is_identical_plan_path_and_every_reference(run, tmp_path) -> None:
    """Replayed through bench/b6_replay.py's measurement, so the benchmark cannot rot (no timing asserted)."""
    import sys

    sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "bench"))
    import b6_replay

    m = b6_replay.measure(run["bag"], run_wall_s=1.0, nodes=("trajectory_node",), rates=(20.0,), out=tmp_path)
    assert not m["problems"], m["problems"]
    replayed = m["replays"]["trajectory_node"]
    assert "inputs /clock; outputs /diagnostics, /reference/current, /reference/path, /reference/plan" in replayed["stdout"]
    assert "IDENTICAL to the recording" in replayed["stdout"]
    ours, _ = read_anyreader(tmp_path / "trajectory_node" / "bag")
    recorded, _ = read_anyreader(run["bag"])
    ticks = len(recorded["/clock"])
    assert replayed["ticks"] == ticks
    assert len(ours["/reference/current"]) == len(recorded["/reference/current"]) == ticks - 1  # none for the last
    assert len(ours["/reference/plan"]) == len(ours["/reference/path"]) == 1
    # Every message of the bag but those of a type not installed here (bag-play names them; tf2_msgs on pip's ROS).
    skipped = set(unplayable(run["raw"]))
    assert m["plays"][20.0]["messages"] == len([m for m in run["raw"].messages if m.topic not in skipped])


def _children(pid: int) -> list[int]:
    out = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid:
            out.append(int(stat.parent.name))
    return out


def test_ctrl_c_stops_a_replay_with_its_node_and_closes_the_bag(run, tmp_path) -> None:
    """Started without the loopback setting: the replay puts it in the node's environment."""
    from .replay_helpers import ros_env

    env = ros_env()
    env.pop("ROS_AUTOMATIC_DISCOVERY_RANGE")
    proc = start("youbot-replay", run["bag"], "--node", "controller_node", "--out", tmp_path / "r", env=env)
    wait_for_line(proc, "inputs /clock")  # the node is up and being fed
    nodes = _children(proc.pid)
    assert nodes
    for pid in nodes:
        assert b"ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST" in Path(f"/proc/{pid}/environ").read_bytes().split(b"\0")
    code, _, err = interrupt(proc, signal.SIGINT)
    assert code == 130 and "Traceback" not in err, err
    assert "interrupted; the node was stopped" in err
    assert not [p for p in nodes if Path(f"/proc/{p}").exists()]
    assert (tmp_path / "r" / "bag" / "metadata.yaml").is_file()


def test_a_truncated_bag_is_replayed_and_compared_up_to_its_last_complete_tick(run, tmp_path) -> None:
    """A crash cuts the recording inside a tick: its inputs are there, some of its outputs are not. The replay
    leaves that tick out on both sides and says so; the rest is identical (issue 32 item 7)."""
    import shutil

    cut = tmp_path / "cut"
    shutil.copytree(run["bag"], cut)
    mcap = next(cut.glob("*.mcap"))
    data = mcap.read_bytes()
    mcap.write_bytes(data[: int(len(data) * 0.6)])  # 60 %: mid-run, inside some tick
    proc = cli("youbot-replay", cut, "--node", "controller_node", "--out", tmp_path / "out")
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "warning: the bag is truncated" in proc.stderr and "up to its last complete tick" in proc.stderr
    notes = [line for line in proc.stdout.splitlines() if "note: the bag is truncated" in line]
    assert len(notes) == 1 and "the cut-off tick at" in notes[0], proc.stdout
    verdict = proc.stdout.strip().splitlines()[-1]
    assert verdict.startswith("youbot-replay: IDENTICAL to the recording up to its last complete tick, t = "), verdict
    last = float(verdict.split("t = ")[1].split(" s")[0])
    assert 0.0 < last < run["raw"].messages[-1].time_ns * 1e-9
