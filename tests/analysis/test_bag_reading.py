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

from youbot_bringup.analysis import bag as bagmod
from youbot_bringup.analysis.background import BackgroundJob
from youbot_bringup.analysis.bag import Bag, TopicMessages, read_bag


def _reference(path) -> Bag:
    """The same bag read message by message with AnyReader (the path the fast one replaces)."""
    store = bagmod._typestore()
    ref = Bag(path, topics=TopicMessages(store))
    (mcap,) = sorted(path.glob("*.mcap"))
    bagmod._read_anyreader(mcap, ref, store)
    return ref


def test_the_scan_gives_what_anyreader_gives(default_bag):
    fast, ref = read_bag(default_bag), _reference(default_bag)
    store = bagmod._typestore()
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
    decoded = np.array([m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for _, m in bag.topics[topic]])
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
    from youbot_bringup.mcap_scan import scan_mcap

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


def test_background_job_reports_its_steps():
    seen = []
    job = BackgroundJob(lambda step: [step(1) for _ in range(7)], "seven steps")
    job.join(seen.append)
    assert sum(seen) == 7


@pytest.mark.parametrize("exc, words", [(YoubotError("the bag lacks /cube/pose"), "the bag lacks /cube/pose"),
                                         (ValueError("bad frame"), "ValueError: bad frame")])
def test_background_job_failure_is_one_clear_error(exc, words):
    def job(step):
        step(2)
        raise exc

    seen = []
    with pytest.raises(YoubotError, match="drawing the thing failed") as info:
        BackgroundJob(job, "the thing").join(seen.append)
    assert words in str(info.value) and sum(seen) == 2


def test_background_job_cancel_stops_the_child():
    job = BackgroundJob(lambda step: time.sleep(60), "a long drawing")
    pid = job._pid
    assert pid > 0
    start = time.monotonic()
    job.cancel()
    assert time.monotonic() - start < 10
    with pytest.raises(ChildProcessError):
        os.waitpid(pid, 0)  # reaped: no zombie left behind
