"""The pure parts of playback and replay: the fast MCAP scan against the mcap package, QoS both
ways, windows, schedules, ticks; and the worked examples in the modules' docstrings."""

from __future__ import annotations

import doctest

import pytest
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from youbot_bringup import bag_play, bag_qos, mcap_scan, replay
from youbot_bringup.bag_play import PlayError, read_raw, window
from youbot_bringup.recover import read_surviving, recover, source_mcap
from youbot_ros import qos

from .helpers import write_tiny_bag


@pytest.mark.parametrize("module", [bag_play, bag_qos, mcap_scan, replay], ids=lambda m: m.__name__)
def test_the_worked_examples_in_the_docstrings_hold(module) -> None:
    result = doctest.testmod(module)
    assert result.failed == 0


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    base = tmp_path_factory.mktemp("tiny")
    return {"chunked": write_tiny_bag(base / "chunked"), "one_chunk": write_tiny_bag(base / "one", chunk_per_message=False),
            "no_qos": write_tiny_bag(base / "no_qos", qos=False), "base": base}


@pytest.mark.parametrize("shape", ["chunked", "one_chunk"])
def test_the_fast_scan_gives_what_the_mcap_stream_reader_gives_whole_and_cut_anywhere(tiny, tmp_path, shape) -> None:
    """read_surviving (the mcap package's StreamReader) is the oracle, on the whole file and on every cut of it."""
    path = source_mcap(tiny[shape])
    data = path.read_bytes()
    cuts = [*range(0, len(data), max(1, len(data) // 97)), len(data) - 1, len(data)]
    for cut in cuts:
        part = tmp_path / "cut.mcap"
        part.write_bytes(data[:cut])
        fast, ref = mcap_scan.scan_mcap(part), read_surviving(part)
        if cut < len(mcap_scan.MCAP_MAGIC):
            assert fast is None
            continue
        assert fast.connections == ref.connections, cut
        assert fast.channel_metadata == ref.channel_metadata, cut
        assert fast.messages == ref.messages, cut
        assert fast.complete == ref.complete, cut
    whole = mcap_scan.scan_mcap(path)
    assert whole.complete and len(whole.messages) == 41  # 20 ticks of 2 topics and the config


def test_compressed_chunks_are_left_to_the_reference_reader(tmp_path) -> None:
    from rosbags.rosbag2 import CompressionFormat, CompressionMode, StoragePlugin, Writer

    from .helpers import TS, serialize, stamp

    writer = Writer(tmp_path / "z", version=9, storage_plugin=StoragePlugin.MCAP)
    writer.set_compression(CompressionMode.STORAGE, CompressionFormat.ZSTD)
    writer.open()
    conn = writer.add_connection("/clock", "rosgraph_msgs/msg/Clock", typestore=TS)
    writer.write(conn, 5, serialize("rosgraph_msgs/msg/Clock", clock=stamp(5)))
    writer.close()
    path = source_mcap(tmp_path / "z")
    assert mcap_scan.scan_mcap(path) is None
    assert [m.time_ns for m in read_raw(tmp_path / "z").messages] == [5]  # read by the reference instead


@pytest.mark.parametrize("profile", [qos.STREAM, qos.LATCHED, qos.BEST_EFFORT], ids=["stream", "latched", "best-effort"])
def test_qos_survives_the_trip_through_the_bag(profile: QoSProfile) -> None:
    assert bag_qos.from_bag_qos(bag_qos.to_bag_qos(profile)) == profile


def test_the_bag_qos_wins_and_the_registry_fills_in_for_a_bag_without(tiny) -> None:
    with_qos, without = read_raw(tiny["chunked"]), read_raw(tiny["no_qos"])
    for bag, source in ((with_qos, "bag"), (without, "graph")):
        config, clock = bag.channels["/task/config"], bag.channels["/clock"]
        assert config.qos_source == clock.qos_source == source
        assert config.profile == qos.LATCHED and clock.profile == qos.STREAM
        assert bag_qos.is_latched(config.profile) and not bag_qos.is_latched(clock.profile)


def test_a_recovered_bag_keeps_the_recorded_qos(tiny) -> None:
    recover(tiny["chunked"], tiny["base"] / "recovered")
    bag = read_raw(tiny["base"] / "recovered")
    assert bag.channels["/task/config"].qos_source == "bag"
    assert bag.channels["/task/config"].profile.durability == DurabilityPolicy.TRANSIENT_LOCAL


def test_a_window_keeps_recorded_order_within_a_stamp_and_the_latched_head(tiny) -> None:
    bag = read_raw(tiny["chunked"])
    # At t = 0 the recording has /task/config, /clock, /cube/pose in that order: kept.
    assert [m.topic for m in bag.messages[:3]] == ["/task/config", "/clock", "/cube/pose"]
    win = window(bag, ["/clock", "/task/config"], start_s=0.05, duration_s=0.03,
                 latched=lambda t: bag_qos.is_latched(bag.channels[t].profile))
    assert [(m.time_ns, m.topic) for m in win] == [(50_000_000, "/task/config"), (50_000_000, "/clock"),
                                                   (60_000_000, "/clock"), (70_000_000, "/clock")]
    with pytest.raises(PlayError, match=r"no message of the selected topics in the window \[1, 1.5\) s"):
        window(bag, ["/clock"], start_s=1.0, duration_s=0.5)


def test_the_schedule_divides_recorded_spacing_by_the_rate_and_clock_steps_throttle() -> None:
    assert [bag_play.due_s(t, 0, 4.0) for t in (0, 10_000_000, 1_000_000_000)] == [0.0, 0.0025, 0.25]
    assert bag_play.clock_step(None) is None and bag_play.clock_step(0.0) == 1
    assert bag_play.clock_step(40.0) == 25_000_000
    sent, last = [], None
    for t in range(0, 100_000_000, 10_000_000):  # ticks every 10 ms, clock at 40 Hz of recorded time
        if bag_play.clock_due(t, last, bag_play.clock_step(40.0)):
            sent.append(t)
            last = t
    assert sent == [0, 30_000_000, 60_000_000, 90_000_000]


def test_ticks_group_inputs_by_stamp_in_recorded_order(tiny) -> None:
    bag = read_raw(tiny["chunked"])
    ticks = replay.group_ticks(bag, ["/clock", "/cube/pose"])
    assert len(ticks) == 20 and [t.stamp_ns for t in ticks[:2]] == [0, 10_000_000]
    assert [m.topic for m in ticks[0].messages] == ["/clock", "/cube/pose"]


def test_the_registry_names_each_nodes_outputs() -> None:
    assert replay.graph_outputs("controller_node") == {"/arm/command", "/gripper/command", "/cmd_vel", "/ee_error",
                                                       "/diagnostics"}
    assert replay.graph_outputs("odometry_node") == {"/odom", "/diagnostics"}
    assert replay.graph_outputs("my_node") == set()


def test_qos_policies_share_rmw_values_with_the_bag_enums() -> None:
    """to_bag_qos maps by value: the rmw enums and rosbags' must agree on the values used here."""
    from rosbags.interfaces import QosDurability, QosHistory, QosReliability

    assert QosReliability(int(ReliabilityPolicy.RELIABLE)).name == "RELIABLE"
    assert QosReliability(int(ReliabilityPolicy.BEST_EFFORT)).name == "BEST_EFFORT"
    assert QosDurability(int(DurabilityPolicy.TRANSIENT_LOCAL)).name == "TRANSIENT_LOCAL"
    assert QosDurability(int(DurabilityPolicy.VOLATILE)).name == "VOLATILE"
    assert QosHistory(int(HistoryPolicy.KEEP_LAST)).name == "KEEP_LAST"


@pytest.mark.parametrize("module, argv, network", [
    (bag_play, ["some.mcap", "--rate", "0"], False),
    (bag_play, ["some.mcap", "--rate", "0", "--network"], True),
    (replay, ["some.mcap", "--node", "no_such_node", "--out", "unused"], False),
], ids=["bag-play", "bag-play-network", "replay"])
def test_dds_discovery_is_loopback_before_anything_else_unless_network(monkeypatch, module, argv, network) -> None:
    """Both commands set ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST first (here they then refuse the input)."""
    import os

    monkeypatch.delenv("ROS_AUTOMATIC_DISCOVERY_RANGE", raising=False)
    assert module.main(argv) == 2
    assert os.environ.get("ROS_AUTOMATIC_DISCOVERY_RANGE") == (None if network else "LOCALHOST")


def test_b10_stores_the_qos_as_it_says_and_runs_at_tiny_size(tmp_path) -> None:
    """bench/b10_bag_qos.py (issue 16's open point): 'channel' puts the registry's profile into every MCAP
    channel and none into metadata.yaml, 'full' into both, 'none' into neither (no timing asserted)."""
    import sys
    from pathlib import Path

    import yaml

    sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "bench"))
    import b10_bag_qos

    from youbot_bringup.graph import RECORDED_TOPICS

    for way, in_channel, in_yaml in (("none", False, False), ("full", True, True), ("channel", True, False)):
        b10_bag_qos.write_bag(tmp_path / way, way)
        scan = mcap_scan.scan_mcap(source_mcap(tmp_path / way))
        offered = {topic: bag_qos.offered_qos(scan.channel_metadata.get(cid, {}))
                   for cid, (topic, _) in scan.connections.items()}
        assert len(offered) == len(RECORDED_TOPICS) and all(bool(q) == in_channel for q in offered.values()), way
        if in_channel:
            assert all(bag_qos.from_bag_qos(q[0]) == bag_qos.graph_profile(t) for t, q in offered.items()), way
        meta = yaml.safe_load((tmp_path / way / "metadata.yaml").read_text(encoding="utf-8"))
        stored = [t["topic_metadata"]["offered_qos_profiles"]
                  for t in meta["rosbag2_bagfile_information"]["topics_with_message_count"]]
        assert all(bool(q) == in_yaml for q in stored), way
    result = b10_bag_qos.run(quick=True)
    assert result["id"] == "B10" and set(result["seconds"]) == {"none", "full", "channel"}


def test_drain_receives_what_is_queued_even_when_the_last_message_is_long_past(ros_context, executor, tmp_path) -> None:
    """The end of a recording (recorder.drain, used by the in-process graph, the recorder process and the
    replay): under load the plant's final tick came > 0.3 s after the recorder's previous message, drain
    returned at once, and the final /clock, /plant/result and the controller's last /ee_error were lost
    (a short-run bag lacked its last tick). What is queued when drain is called must be recorded."""
    import time

    import rclpy
    from std_msgs.msg import String

    from youbot_bringup.recorder import Recorder, drain

    recorder = Recorder(tmp_path / "bag", [("/plant/result", "std_msgs/msg/String")], context=ros_context)
    node = rclpy.create_node("finisher", context=ros_context)
    pub = node.create_publisher(String, "/plant/result", qos.LATCHED)
    for n in (recorder, node):
        executor.add_node(n)
    deadline = time.monotonic() + 30
    while pub.get_subscription_count() < 1 and time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.05)
    assert pub.get_subscription_count() == 1
    try:
        recorder.last_message = time.monotonic() - 10.0  # the previous message, long ago
        pub.publish(String(data='{"success": true}'))
        drain(executor, recorder)
        assert recorder.counts["/plant/result"] == 1
    finally:
        recorder.close()
        for n in (recorder, node):
            executor.remove_node(n)
            n.destroy_node()


def test_the_recorder_takes_joint_states_only_once_every_awaited_topic_has_a_publisher(
        tmp_path, ros_context, executor, spin_until) -> None:
    """With ``await_publishers`` the recorder's /joint_states subscription (which the plant's start waits
    for) appears only after a publisher on each awaited topic has been matched; until then the plant
    would see one subscriber fewer and not tick, so no awaited topic's first ticks go unrecorded."""
    import rclpy
    from rclpy.parameter import Parameter
    from nav_msgs.msg import Odometry
    from sensor_msgs.msg import JointState
    from std_msgs.msg import String

    from youbot_bringup.graph import awaited_publishers
    from youbot_bringup.recorder import Recorder

    assert "/odom" in awaited_publishers(["odometry_node"]) and "/joint_states" not in awaited_publishers(["plant_node"])
    recorded = [("/joint_states", "sensor_msgs/msg/JointState"), ("/odom", "nav_msgs/msg/Odometry"),
                ("/plant/result", "std_msgs/msg/String")]
    recorder = Recorder(tmp_path / "bag", recorded, context=ros_context,
                        parameter_overrides=[Parameter("await_publishers", value="/odom,/plant/result")])
    plant = rclpy.create_node("plant_stand_in", context=ros_context)
    states = plant.create_publisher(JointState, "/joint_states", qos.STREAM)
    plant.create_publisher(String, "/plant/result", qos.LATCHED)
    for n in (recorder, plant):
        executor.add_node(n)
    try:
        spin_until(lambda: recorder.unmatched() == ["/odom"], timeout_s=30)
        spin_until(lambda: False, timeout_s=0.5)
        assert recorder.unmatched() == ["/odom"] and states.get_subscription_count() == 0
        odometry = rclpy.create_node("odometry_stand_in", context=ros_context)
        odometry.create_publisher(Odometry, "/odom", qos.STREAM)
        executor.add_node(odometry)
        assert spin_until(lambda: states.get_subscription_count() == 1, timeout_s=30)
        assert recorder.unmatched() == []
    finally:
        recorder.close()
