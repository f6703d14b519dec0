"""The fast MCAP scan against the reference, the mcap package's StreamReader: whole files and every cut."""

from __future__ import annotations

import pytest

from youbot_bag import mcap_scan
from youbot_bag.bag_play import read_raw
from youbot_bag.mcap_scan import read_surviving
from youbot_bag.recover import source_mcap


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
        assert fast.definitions == ref.definitions, cut
    whole = mcap_scan.scan_mcap(path)
    assert whole.complete and len(whole.messages) == 41  # 20 ticks of 2 topics and the config
    assert set(whole.definitions) == {"rosgraph_msgs/msg/Clock", "geometry_msgs/msg/PoseStamped", "std_msgs/msg/String"}
    assert {encoding for encoding, _ in whole.definitions.values()} == {"ros2msg"}
    assert whole.definitions["std_msgs/msg/String"][1].strip() == "string data"


def test_compressed_chunks_are_left_to_the_reference_reader(tmp_path) -> None:
    from rosbags.rosbag2 import CompressionFormat, CompressionMode, StoragePlugin, Writer

    from tests.youbot_bringup.replay_helpers import TS, serialize, stamp

    writer = Writer(tmp_path / "z", version=9, storage_plugin=StoragePlugin.MCAP)
    writer.set_compression(CompressionMode.STORAGE, CompressionFormat.ZSTD)
    writer.open()
    conn = writer.add_connection("/clock", "rosgraph_msgs/msg/Clock", typestore=TS)
    writer.write(conn, 5, serialize("rosgraph_msgs/msg/Clock", clock=stamp(5)))
    writer.close()
    path = source_mcap(tmp_path / "z")
    assert mcap_scan.scan_mcap(path) is None
    assert [m.time_ns for m in read_raw(tmp_path / "z").messages] == [5]  # read by the reference instead
