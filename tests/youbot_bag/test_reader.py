"""open_bag, the one reader: small bags written into tmp_path with the real writers, read back.

rosbags' AnyReader is the oracle where it can read the bag (complete, indexed bags); the mcap
package's StreamReader (read_surviving) where only a stream reader can (a file cut short).
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest
from rosbags.highlevel import AnyReader
from rosbags.rosbag2 import CompressionFormat, CompressionMode, StoragePlugin, Writer
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from youbot_bag.bag_qos import from_bag_qos, to_bag_qos
from youbot_bag.errors import BagError
from youbot_bag.mcap_scan import read_surviving
from youbot_bag.reader import COMPLETE, open_bag
from youbot_bag.recover import recover
from youbot_bag.typestore import typestore
from youbot_core.errors import InputError
from youbot_ros import qos

TS = get_typestore(Stores.ROS2_JAZZY)
T = TS.types
#: (topic, log time ns, message) in the order they are written: out of time order across topics, ties included.
WRITES = [("/clock", 0, "c0"), ("/task/config", 0, "cfg"), ("/cube/pose", 0, "p0"), ("/clock", 10, "c1"),
          ("/cube/pose", 10, "p1"), ("/clock", 30, "c3"), ("/cube/pose", 20, "p2"), ("/clock", 20, "c2"),
          ("/task/config", 25, "cfg2"), ("/cube/pose", 30, "p3")]
TYPES = {"/clock": "rosgraph_msgs/msg/Clock", "/cube/pose": "geometry_msgs/msg/PoseStamped",
         "/task/config": "std_msgs/msg/String"}


def payload(topic: str, t_ns: int, label: str) -> bytes:
    stamp = T["builtin_interfaces/msg/Time"](sec=0, nanosec=t_ns)
    if topic == "/clock":
        msg = T["rosgraph_msgs/msg/Clock"](clock=stamp)
    elif topic == "/cube/pose":
        pose = T["geometry_msgs/msg/Pose"](position=T["geometry_msgs/msg/Point"](x=t_ns * 1e-3, y=0.0, z=0.025),
                                           orientation=T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0))
        msg = T["geometry_msgs/msg/PoseStamped"](header=T["std_msgs/msg/Header"](stamp=stamp, frame_id=label),
                                                 pose=pose)
    else:
        msg = T["std_msgs/msg/String"](data=label)
    return bytes(TS.serialize_cdr(msg, TYPES[topic]))


def write(path: Path, *, plugin: StoragePlugin = StoragePlugin.MCAP, compress: bool = False,
          chunk_per_message: bool = True) -> Path:
    """:data:`WRITES` with the rosbags Writer (rosbag2 v9), as the recorder writes: a chunk per message."""
    writer = Writer(path, version=9, storage_plugin=plugin)
    if compress:
        writer.set_compression(CompressionMode.STORAGE, CompressionFormat.ZSTD)
    writer.open()
    conns = {topic: writer.add_connection(topic, msgtype, typestore=TS,
                                          offered_qos_profiles=[to_bag_qos(qos.LATCHED if topic == "/task/config"
                                                                           else qos.STREAM)])
             for topic, msgtype in TYPES.items()}
    for topic, t_ns, label in WRITES:
        writer.write(conns[topic], t_ns, payload(topic, t_ns, label))
        if chunk_per_message and plugin == StoragePlugin.MCAP and not compress:
            writer.storage.close_chunk()
    writer.close()
    return path


def expected(start_ns: int | None = None, stop_ns: int | None = None) -> list[tuple[str, int, bytes]]:
    """What was written, in log-time order, recorded order within one log time, in [start, stop)."""
    every = sorted(((topic, t, payload(topic, t, label)) for topic, t, label in WRITES), key=lambda m: m[1])
    return [m for m in every if (start_ns is None or m[1] >= start_ns) and (stop_ns is None or m[1] < stop_ns)]


def anyreader(path: Path, **window) -> list[tuple[str, int, bytes]]:
    with AnyReader([path], default_typestore=TS) as reader:
        return [(c.topic, t, bytes(raw)) for c, t, raw in reader.messages(**window)]


def read(path: Path, **window) -> list[tuple[str, int, bytes]]:
    with open_bag(path, **window) as bag:
        return list(bag)


@pytest.fixture(scope="module")
def written(tmp_path_factory) -> Path:
    return write(tmp_path_factory.mktemp("reader") / "bag")


def the_mcap(bag: Path) -> Path:
    (path,) = bag.glob("*.mcap")
    return path


def test_every_message_comes_as_topic_int_ns_and_the_written_bytes_in_log_time_order(written) -> None:
    got = read(written)
    assert got == expected()
    assert all(type(t) is int for _, t, _ in got)
    assert [(t, topic) for topic, t, _ in got][:3] == [(0, "/clock"), (0, "/task/config"), (0, "/cube/pose")]
    assert sorted(got, key=lambda m: m[1]) == got == anyreader(written)  # rosbags' reader: the same messages


@pytest.mark.parametrize("window", [{}, {"start_ns": 10}, {"stop_ns": 20}, {"start_ns": 10, "stop_ns": 25},
                                    {"start_ns": 25, "stop_ns": 26}, {"start_ns": 31}, {"start_ns": 20, "stop_ns": 10},
                                    {"start_ns": 0, "stop_ns": 0}], ids=str)
def test_start_ns_is_inclusive_and_stop_ns_exclusive_as_anyreaders_start_and_stop(written, window) -> None:
    got = read(written, **window)
    assert got == expected(window.get("start_ns"), window.get("stop_ns"))
    oracle = {"start": window.get("start_ns"), "stop": window.get("stop_ns")}
    assert got == anyreader(written, **oracle)


def test_each_topic_has_its_type_count_and_offered_qos(written) -> None:
    with open_bag(written) as bag:
        topics = bag.topics
        assert bag.complete and bag.reason == COMPLETE and bag.recovered == ""
        config = bag.deserialize(next(raw for topic, _, raw in bag if topic == "/task/config"), TYPES["/task/config"])
    assert {name: (t.msgtype, t.count) for name, t in topics.items()} == {
        "/clock": ("rosgraph_msgs/msg/Clock", 4), "/cube/pose": ("geometry_msgs/msg/PoseStamped", 4),
        "/task/config": ("std_msgs/msg/String", 2)}
    assert from_bag_qos(topics["/task/config"].offered_qos[0]) == qos.LATCHED
    assert from_bag_qos(topics["/clock"].offered_qos[0]) == qos.STREAM
    assert config.data == "cfg"


def test_a_bag_directory_without_metadata_yaml_reads_as_with_it(written, tmp_path) -> None:
    """A killed recorder never writes metadata.yaml; a bare .mcap file has none either."""
    bare = tmp_path / "no_metadata"
    bare.mkdir()
    shutil.copy(the_mcap(written), bare / "run_0.mcap")
    assert not (bare / "metadata.yaml").exists()
    assert read(bare) == read(the_mcap(written)) == read(written) == expected()
    with open_bag(bare) as bag:
        assert bag.complete  # the file has its footer


@pytest.mark.parametrize("chunk_per_message", [True, False], ids=["chunk-per-message", "one-chunk"])
def test_a_truncated_mcap_gives_every_message_before_the_cut_and_says_where_it_broke(tmp_path, chunk_per_message) -> None:
    whole = the_mcap(write(tmp_path / "bag", chunk_per_message=chunk_per_message))
    data = whole.read_bytes()
    seen = {"nothing readable": 0, "cut short": 0, "complete": 0}
    for cut in range(0, len(data) - 1, max(1, len(data) // 60)):
        killed = tmp_path / f"killed_{cut}"
        killed.mkdir()
        (killed / "killed_0.mcap").write_bytes(data[:cut])
        if cut < 8:  # not even the MCAP magic
            with pytest.raises(BagError, match="not a readable bag: killed_0.mcap is empty" if cut == 0 else
                               "not a readable bag: it is not an MCAP file"):
                read(killed)
            continue
        reference = read_surviving(killed / "killed_0.mcap")  # the stream reader: the oracle of a cut file
        if not reference.messages:
            with pytest.raises(BagError, match="no message could be read"):
                read(killed)
            seen["nothing readable"] += 1
            continue
        with open_bag(killed) as bag:
            got, complete, reason = list(bag), bag.complete, bag.reason
        topics = {cid: topic for cid, (topic, _) in reference.connections.items()}
        assert got == sorted(((topics[cid], t, raw) for cid, t, raw in reference.messages), key=lambda m: m[1]), cut
        assert set(got) <= set(expected()), cut
        assert complete == reference.complete, cut  # a cut inside the summary leaves every message and the footer
        if not complete:
            assert reason.startswith("killed_0.mcap: unreadable after ") and "cut short" in reason, reason
        seen["complete" if complete else "cut short"] += 1
    assert seen["cut short"] > 10 and seen["nothing readable"] > 0, seen


def test_a_compressed_mcap_is_read_by_anyreader_and_cut_short_by_the_stream_reader(tmp_path) -> None:
    """ros2 bag record's default (zstd chunks): the scan leaves it to AnyReader; cut short, AnyReader refuses
    it and the stream reader takes what precedes the break."""
    from youbot_bag.mcap_scan import scan_mcap

    zstd = write(tmp_path / "zstd", compress=True)
    assert scan_mcap(the_mcap(zstd)) is None  # compressed chunks: not the scan's
    assert read(zstd) == expected()
    data = the_mcap(zstd).read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: len(data) * 3 // 4])
    reference = read_surviving(cut)
    assert reference.messages and not reference.complete
    with open_bag(cut) as bag:
        assert not bag.complete and bag.reason.startswith("cut.mcap: ") and reference.reason in bag.reason
        assert len(list(bag)) == len(reference.messages)


def test_a_sqlite3_bag_is_read_by_anyreader(tmp_path) -> None:
    bag = write(tmp_path / "sqlite", plugin=StoragePlugin.SQLITE3)
    assert not list(bag.glob("*.mcap")) and list(bag.glob("*.db3"))
    assert read(bag) == expected() == anyreader(bag)


def test_a_split_bag_reads_as_one_in_log_time_order(tmp_path) -> None:
    """rosbag2 splits a long recording into several files; the reader takes them in name order."""
    first, second = write(tmp_path / "a"), write(tmp_path / "b")
    split = tmp_path / "split"
    split.mkdir()
    shutil.copy(the_mcap(first), split / "split_0.mcap")
    shutil.copy(the_mcap(second), split / "split_1.mcap")
    once = expected()
    both = sorted(once + once, key=lambda m: m[1])  # stable: split_0's before split_1's at one log time
    assert read(split) == both
    with open_bag(split) as bag:
        assert bag.topics["/clock"].count == 8


def test_a_type_the_jazzy_store_lacks_is_decoded_with_the_bags_own_definition(tmp_path) -> None:
    store = get_typestore(Stores.ROS2_JAZZY)
    store.register(get_types_from_msg("std_msgs/Header header\nstring text\nfloat64[] values", "my_msgs/msg/Note"))
    Note = store.types["my_msgs/msg/Note"]
    path = tmp_path / "own_type"
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        conn = writer.add_connection("/my/notes", "my_msgs/msg/Note", typestore=store)
        for k in range(3):
            header = store.types["std_msgs/msg/Header"](stamp=store.types["builtin_interfaces/msg/Time"](sec=k, nanosec=5),
                                                        frame_id="odom")
            note = Note(header=header, text=f"note {k}", values=np.arange(k, dtype=float))
            writer.write(conn, k, store.serialize_cdr(note, "my_msgs/msg/Note"))
    with open_bag(path) as bag:
        notes = [bag.deserialize(raw, "my_msgs/msg/Note") for _, _, raw in bag]
        assert bag.topics["/my/notes"].msgtype == "my_msgs/msg/Note"
    assert [(n.text, n.header.stamp.sec, list(n.values)) for n in notes] == [
        ("note 0", 0, []), ("note 1", 1, [0.0]), ("note 2", 2, [0.0, 1.0])]
    assert "my_msgs/msg/Note" not in typestore().fielddefs  # the shared store is never changed


def test_a_type_defined_in_idl_is_decoded_with_the_bags_idl_schema(tmp_path) -> None:
    """rosbag2 writes an IDL-defined type's schema as ros2idl; the reader parses it as AnyReader does."""
    from mcap.writer import Writer as McapWriter

    idl = "module my_msgs {\n  module msg {\n    struct Note {\n      string text;\n    };\n  };\n};\n"
    path = tmp_path / "idl.mcap"
    with path.open("wb") as fh:
        writer = McapWriter(fh)
        writer.start("ros2", "test")
        schema = writer.register_schema("my_msgs/msg/Note", "ros2idl", f"{'=' * 80}\nIDL: my_msgs/msg/Note\n{idl}".encode())
        channel = writer.register_channel("/my/notes", "cdr", schema)
        for k in range(2):  # a struct of one string is laid out as std_msgs/String
            writer.add_message(channel, k, payload("/task/config", k, f"note {k}"), k)
        writer.finish()
    with open_bag(path) as bag:
        assert [bag.deserialize(raw, "my_msgs/msg/Note").text for _, _, raw in bag] == ["note 0", "note 1"]


def test_a_rosbag1_file_comes_as_cdr(tmp_path) -> None:
    from rosbags.rosbag1 import Writer as Writer1

    ros1 = get_typestore(Stores.ROS1_NOETIC)
    path = tmp_path / "old.bag"
    with Writer1(path) as writer:
        conn = writer.add_connection("/chatter", "std_msgs/msg/String", typestore=ros1)
        for k in range(3):
            writer.write(conn, 100 + k, ros1.serialize_ros1(ros1.types["std_msgs/msg/String"](data=f"hello {k}"),
                                                            "std_msgs/msg/String"))
    with open_bag(path) as bag:
        got = [(topic, t, bag.deserialize(raw, "std_msgs/msg/String").data) for topic, t, raw in bag]
    assert got == [("/chatter", 100, "hello 0"), ("/chatter", 101, "hello 1"), ("/chatter", 102, "hello 2")]


def test_a_recovered_bag_says_so(written, tmp_path) -> None:
    recover(written, tmp_path / "recovered")
    with open_bag(tmp_path / "recovered") as bag:
        assert bag.complete and bag.recovered.startswith(f"{len(WRITES)} messages recovered from ")
        assert list(bag) == expected()


def test_a_closed_bag_is_not_read_again(written) -> None:
    with open_bag(written) as bag:
        pass
    with pytest.raises(ValueError, match="the bag is closed"):
        list(bag)


def test_a_topic_recorded_with_two_types_is_refused(tmp_path) -> None:
    path = tmp_path / "two_types"
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        a = writer.add_connection("/x", "std_msgs/msg/String", typestore=TS)
        b = writer.add_connection("/x", "std_msgs/msg/Float64", typestore=TS)
        writer.write(a, 0, TS.serialize_cdr(T["std_msgs/msg/String"](data="a"), "std_msgs/msg/String"))
        writer.write(b, 1, TS.serialize_cdr(T["std_msgs/msg/Float64"](data=1.0), "std_msgs/msg/Float64"))
    with pytest.raises(BagError) as info:
        read(path)
    assert str(info.value) == f"{str(path)!r}: topic /x is recorded with two types, std_msgs/msg/String and std_msgs/msg/Float64"


def bad_paths(base: Path) -> dict[str, tuple[Path, str]]:
    """Each bad path and the one line the reader says about it."""
    (base / "empty").mkdir()
    (base / "other").mkdir()
    (base / "other" / "notes.txt").write_text("hello\n", encoding="utf-8")
    (base / "notes.mcap").write_text("not a bag\n", encoding="utf-8")
    (base / "notes.txt").write_text("not a bag\n", encoding="utf-8")
    (base / "magic.mcap").write_bytes(b"\x89MCAP0\r\n")  # a recorder killed as it opened the file
    (base / "killed").mkdir()
    (base / "killed" / "killed_0.mcap").write_bytes(b"")  # ... or before it wrote anything
    q = lambda p: repr(str(p))  # noqa: E731
    return {
        "missing": (base / "nope", f"{q(base / 'nope')}: no such file or directory"),
        "empty-dir": (base / "empty", f"{q(base / 'empty')}: not a bag: no .mcap file and no metadata.yaml in the "
                                      "directory"),
        "dir-of-other-files": (base / "other", f"{q(base / 'other')}: not a bag: no .mcap file and no metadata.yaml "
                                               "in the directory"),
        "text-named-mcap": (base / "notes.mcap", f"{q(base / 'notes.mcap')}: not a readable bag: it is not an MCAP "
                                                 "file (no MCAP magic at its start) and rosbags cannot read it ("),
        "text": (base / "notes.txt", f"{q(base / 'notes.txt')}: not a readable bag: it is not an MCAP file (no MCAP "
                                     "magic at its start) and rosbags cannot read it ("),
        "empty-file": (base / "killed", f"{q(base / 'killed')}: not a readable bag: killed_0.mcap is empty"),
        "magic-only": (base / "magic.mcap", f"{q(base / 'magic.mcap')}: not a readable bag: no message could be read "
                                            "(magic.mcap: unreadable after 0 messages"),
    }


def test_a_bad_path_is_one_bag_error_naming_it(tmp_path) -> None:
    for name, (path, says) in bad_paths(tmp_path).items():
        with pytest.raises(BagError) as info:
            read(path)
        message = str(info.value)
        assert isinstance(info.value, InputError), name  # a user's error: the CLIs print it as one line, exit 2
        assert message.startswith(says) and "\n" not in message, (name, message)
