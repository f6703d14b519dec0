"""Reading bags fast: the MCAP scan with decoding on demand equals rosbags' AnyReader; the fallbacks;
the second-core drawing job of youbot-analyze."""

from __future__ import annotations

import os
import time

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap.writer import CompressionType, Writer as McapWriter

from youbot_core.errors import YoubotError
from youbot_core.stamps import stamp_to_ns

from youbot_analysis.background import BackgroundJob
from youbot_analysis.bag import Bag, TopicMessages, read_bag
from youbot_bag.typestore import typestore


def _reference(path) -> Bag:
    """The same bag read message by message with AnyReader (the path the fast one replaces)."""
    from rosbags.highlevel import AnyReader

    store = typestore()
    ref = Bag(path, topics=TopicMessages(store))
    (mcap,) = sorted(path.glob("*.mcap"))
    with AnyReader([mcap], default_typestore=store) as reader:
        for conn in reader.connections:
            ref.msgtypes[conn.topic] = conn.msgtype
            ref.topics.setdefault(conn.topic, [])
        for conn, t_ns, raw in reader.messages():
            ref.topics[conn.topic].append((int(t_ns), reader.deserialize(raw, conn.msgtype)))
    return ref


def test_the_scan_gives_what_anyreader_gives(default_bag):
    fast, ref = read_bag(default_bag), _reference(default_bag)
    store = typestore()
    assert sorted(fast.topics) == sorted(ref.topics) and fast.msgtypes == ref.msgtypes
    for topic in ref.topics:
        assert fast.count(topic) == ref.count(topic), topic
        assert np.array_equal(fast.log_times_ns(topic), ref.log_times_ns(topic)), topic
        mine = [store.serialize_cdr(m, fast.msgtypes[topic]) for _, m in fast.topics[topic]]
        theirs = [store.serialize_cdr(m, ref.msgtypes[topic]) for _, m in ref.topics[topic]]
        assert mine == theirs, topic
    assert not fast.truncated


def test_counts_and_stamps_come_without_decoding(default_bag):
    bag = read_bag(default_bag)
    topic = "/joint_states"
    assert bag.count(topic) > 100 and bag.topics.raw(topic) is not None  # counted, not decoded
    stamps = bag.stamps_ns(topic)
    assert bag.topics.raw(topic) is not None  # stamps read from the payloads' first bytes
    decoded = np.array([stamp_to_ns(m.header.stamp.sec, m.header.stamp.nanosec) for _, m in bag.topics[topic]])
    assert bag.topics.raw(topic) is None  # now decoded, and the same stamps from the messages
    assert np.array_equal(stamps, decoded) and np.array_equal(bag.stamps_ns(topic), decoded)
    assert bag.stamps_ns("/task/config") is None  # a String carries no header


def test_a_compressed_mcap_is_read_by_anyreader(tmp_path, default_bag):
    """The scan handles the recorder's uncompressed chunks only; a zstd file (ros2 bag record's
    default) goes to AnyReader and gives the same messages."""
    (src,) = sorted(default_bag.glob("*.mcap"))
    out = tmp_path / "zstd.mcap"
    with src.open("rb") as fin, out.open("wb") as fout:
        reader = make_reader(fin)
        writer = McapWriter(fout, compression=CompressionType.ZSTD)
        writer.start("ros2", "copy")
        summary = reader.get_summary()
        for schema in summary.schemas.values():
            writer.register_schema(schema.name, schema.encoding, schema.data)
        ids = {}
        for cid, ch in summary.channels.items():
            ids[cid] = writer.register_channel(ch.topic, ch.message_encoding, ch.schema_id, ch.metadata)
        for _, channel, message in reader.iter_messages(log_time_order=False):
            writer.add_message(ids[channel.id], message.log_time, message.data, message.publish_time)
        writer.finish()
    from youbot_bag.mcap_scan import scan_mcap

    assert scan_mcap(out) is None
    bag, ref = read_bag(out), read_bag(default_bag)
    assert not bag.truncated and sorted(bag.topics) == sorted(ref.topics)
    for topic in ("/joint_states", "/ee_error", "/reference/plan"):
        assert np.array_equal(bag.log_times_ns(topic), ref.log_times_ns(topic))
        assert np.array_equal(bag.stamps_ns(topic), ref.stamps_ns(topic))


def test_a_truncated_mcap_keeps_the_messages_before_the_cut(tmp_path, default_bag):
    (src,) = sorted(default_bag.glob("*.mcap"))
    data = src.read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: len(data) // 2])
    bag, whole = read_bag(cut), read_bag(default_bag)
    assert bag.truncated and "cut short" in bag.truncation_reason
    n = bag.count("/joint_states")
    assert 0 < n < whole.count("/joint_states")
    assert np.array_equal(bag.log_times_ns("/joint_states"), whole.log_times_ns("/joint_states")[:n])


def test_background_job_gets_its_input_and_reports_its_steps():
    seen = []
    job = BackgroundJob(lambda n, step: [step(1) for _ in range(n)], "steps", prepare=lambda: time.sleep(0.2))
    job.send(7)
    job.join(seen.append)
    assert sum(seen) == 7


def test_background_job_input_larger_than_a_pipe_does_not_block_the_sender():
    """The child is still preparing (importing matplotlib in youbot-analyze) when the input is sent."""
    big = np.arange(2_000_000, dtype=np.float64)  # 16 MB, far beyond a pipe's 64 KiB
    out = []
    job = BackgroundJob(lambda a, step: step(int(a.sum() == big.sum())), "sum", prepare=lambda: time.sleep(1.0))
    start = time.monotonic()
    job.send(big)
    sent_after = time.monotonic() - start
    job.join(out.append)
    assert out == [1]
    assert sent_after < 0.9  # the sender did not wait for the child's 1 s preparation


@pytest.mark.parametrize("exc, words", [(YoubotError("the bag lacks /cube/pose"), "the bag lacks /cube/pose"),
                                         (ValueError("bad frame"), "ValueError: bad frame")])
def test_background_job_failure_is_one_clear_error(exc, words):
    def job(_payload, step):
        step(2)
        raise exc

    seen = []
    with pytest.raises(YoubotError, match="drawing the thing failed") as info:
        failing = BackgroundJob(job, "the thing")
        failing.send(None)
        failing.join(seen.append)
    assert words in str(info.value) and sum(seen) == 2


@pytest.mark.parametrize("sent", [False, True], ids=["waiting for input", "working"])
def test_background_job_cancel_stops_the_child(sent):
    job = BackgroundJob(lambda _payload, step: time.sleep(60), "a long drawing")
    pid = job._pid
    assert pid > 0
    if sent:
        job.send(None)
    start = time.monotonic()
    job.cancel()
    assert time.monotonic() - start < 10
    with pytest.raises(ChildProcessError):
        os.waitpid(pid, 0)  # reaped: no zombie left behind


def test_bulk_and_message_by_message_extraction_agree(default_bag):
    """extract() reads the per-tick topics in bulk; decoding every topic first forces the
    message-by-message path, which must give the very same signals."""
    from youbot_analysis.signals import JOINT_STATES, extract

    bulk, per_message = read_bag(default_bag), read_bag(default_bag)
    assert bulk.columns(JOINT_STATES) is not None
    for topic in list(per_message.topics):
        per_message.topics[topic]  # decoded: no bulk path left
    assert per_message.columns(JOINT_STATES) is None
    a, b = extract(bulk), extract(per_message)
    for name in ("times", "scene6", "speeds", "xerr", "limited", "saturated"):
        assert np.array_equal(getattr(a, name), getattr(b, name), equal_nan=name == "speeds"), name
    assert all(np.array_equal(x, y) for x, y in zip(a.cube, b.cube)) and len(a.cube) == len(b.cube)
    assert a.latency_ns.keys() == b.latency_ns.keys()
    assert all(np.array_equal(a.latency_ns[t], b.latency_ns[t]) for t in a.latency_ns)


def test_columns_of_random_messages_equal_rosbags_decoding():
    from youbot_analysis.cdr_columns import columns

    store = typestore()
    JointState = store.types["sensor_msgs/msg/JointState"]
    rng = np.random.default_rng(3)

    def header(i):
        return store.types["std_msgs/msg/Header"](store.types["builtin_interfaces/msg/Time"](i, 7 * i), "odom")

    payloads = [_odom_bytes(store, header(i), rng.normal(size=19)) for i in range(50)]
    cols = columns(store, "nav_msgs/msg/Odometry", payloads)
    assert cols is not None and cols.n == 50 and cols.strings["child_frame_id"] == "base_footprint"
    for i, data in enumerate(payloads):
        msg = store.deserialize_cdr(data, "nav_msgs/msg/Odometry")
        assert cols.numbers["header.stamp.sec"][i] == msg.header.stamp.sec
        assert cols.numbers["pose.pose.orientation.w"][i] == msg.pose.pose.orientation.w
        assert np.array_equal(cols.numbers["pose.covariance"][i], msg.pose.covariance)
        assert cols.numbers["twist.twist.angular.z"][i] == msg.twist.twist.angular.z
    # Joint names that change between messages: no common layout, so no columns.
    names = [["a", "b"], ["a", "bb"]]
    states = [store.serialize_cdr(JointState(header(i), n, np.zeros(2), np.zeros(2), np.zeros(0)),
                                  "sensor_msgs/msg/JointState") for i, n in enumerate(names)]
    assert columns(store, "sensor_msgs/msg/JointState", states) is None
    same = [store.serialize_cdr(JointState(header(i), ["a", "b"], np.full(2, i, float), np.zeros(2), np.zeros(0)),
                                "sensor_msgs/msg/JointState") for i in range(3)]
    cols = columns(store, "sensor_msgs/msg/JointState", same)
    assert cols.strings["name"] == ["a", "b"] and cols.numbers["position"].tolist() == [[0, 0], [1, 1], [2, 2]]
    assert cols.numbers["effort"].shape == (3, 0)


def _odom_bytes(store, header, v):
    t = store.types
    pose = t["geometry_msgs/msg/PoseWithCovariance"](
        t["geometry_msgs/msg/Pose"](t["geometry_msgs/msg/Point"](*v[:3]), t["geometry_msgs/msg/Quaternion"](*v[3:7])),
        np.arange(36, dtype=float) * v[7])
    twist = t["geometry_msgs/msg/TwistWithCovariance"](
        t["geometry_msgs/msg/Twist"](t["geometry_msgs/msg/Vector3"](*v[8:11]), t["geometry_msgs/msg/Vector3"](*v[11:14])),
        np.zeros(36))
    return store.serialize_cdr(t["nav_msgs/msg/Odometry"](header, "base_footprint", pose, twist), "nav_msgs/msg/Odometry")


def test_a_topic_on_two_channels_is_read_as_one(tmp_path):
    """ros2 bag record gives a topic a channel per distinct publisher QoS: its messages are one topic."""
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from rosbags.rosbag2 import StoragePlugin, Writer

    from youbot_bag.bag_qos import to_bag_qos

    store = typestore()
    Float64 = store.types["std_msgs/msg/Float64"]
    path = tmp_path / "two_channels"
    reliable, best_effort = (to_bag_qos(QoSProfile(depth=10, reliability=r))
                             for r in (ReliabilityPolicy.RELIABLE, ReliabilityPolicy.BEST_EFFORT))
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as w:
        a = w.add_connection("/x", "std_msgs/msg/Float64", typestore=store, offered_qos_profiles=[reliable])
        b = w.add_connection("/x", "std_msgs/msg/Float64", typestore=store, offered_qos_profiles=[best_effort])
        for t, conn in enumerate((a, b, a, b)):
            w.write(conn, t, store.serialize_cdr(Float64(float(t)), "std_msgs/msg/Float64"))
    bag = read_bag(path)
    assert bag.count("/x") == 4 and [m.data for m in bag.messages("/x")] == [0.0, 1.0, 2.0, 3.0]


def test_holds_and_saturations_read_alike_from_aggregated_and_per_event_diagnostics(tmp_path, default_cfg,
                                                                                   default_run):
    """The nodes publish a state's start and end (youbot_ros.diagnostics); bags recorded before that
    had one status per tick. Both give the run's per-step holds and saturations exactly."""
    from bagfixture import write_sim_bag
    from youbot_analysis.signals import DIAGNOSTICS, extract

    from dataclasses import replace

    # The default task holds joints but clips no speed: add spans of clipped ticks, short and long,
    # to the run's own holds, with one at the first step and one to the end.
    rng, n = np.random.default_rng(5), len(default_run.saturated)
    edges = np.sort(rng.choice(np.arange(1, n - 1), size=40, replace=False))
    saturated = (np.searchsorted(edges, np.arange(n), side="right") % 2 == 1)
    saturated[0], saturated[-3:] = True, True
    run = replace(default_run, saturated=saturated)
    assert run.limited.any() and run.limited.any(axis=1).sum() > 50
    bags = {legacy: read_bag(write_sim_bag(tmp_path / str(legacy), default_cfg, run,
                                           per_event_diagnostics=legacy)) for legacy in (False, True)}
    for bag in bags.values():
        sig = extract(bag)
        np.testing.assert_array_equal(sig.limited, run.limited[: len(sig.limited)])
        np.testing.assert_array_equal(sig.saturated, run.saturated[: len(sig.saturated)])
    per_event = int(run.limited.any(axis=1).sum() + run.saturated.sum())
    assert len(bags[True].topics[DIAGNOSTICS]) == per_event
    assert len(bags[False].topics[DIAGNOSTICS]) < per_event / 5
