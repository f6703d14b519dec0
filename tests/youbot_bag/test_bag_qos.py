"""QoS between rclpy and a bag, both ways; what benchmark B10 stores."""

from __future__ import annotations

import pytest
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from youbot_bag import bag_qos, mcap_scan
from youbot_bag.recover import source_mcap
from youbot_ros import qos


@pytest.mark.parametrize("profile", [qos.STREAM, qos.LATCHED, qos.BEST_EFFORT], ids=["stream", "latched", "best-effort"])
def test_qos_survives_the_trip_through_the_bag(profile: QoSProfile) -> None:
    assert bag_qos.from_bag_qos(bag_qos.to_bag_qos(profile)) == profile


def test_qos_policies_share_rmw_values_with_the_bag_enums() -> None:
    """to_bag_qos maps by value: the rmw enums and rosbags' must agree on the values used here."""
    from rosbags.interfaces import QosDurability, QosHistory, QosReliability

    assert QosReliability(int(ReliabilityPolicy.RELIABLE)).name == "RELIABLE"
    assert QosReliability(int(ReliabilityPolicy.BEST_EFFORT)).name == "BEST_EFFORT"
    assert QosDurability(int(DurabilityPolicy.TRANSIENT_LOCAL)).name == "TRANSIENT_LOCAL"
    assert QosDurability(int(DurabilityPolicy.VOLATILE)).name == "VOLATILE"
    assert QosHistory(int(HistoryPolicy.KEEP_LAST)).name == "KEEP_LAST"


def test_b10_stores_the_qos_as_it_says_and_runs_at_tiny_size(tmp_path) -> None:
    """bench/b10_bag_qos.py (issue 16's open point): 'channel' puts the registry's profile into every MCAP
    channel and none into metadata.yaml, 'full' into both, 'none' into neither (no timing asserted)."""
    import sys
    from pathlib import Path

    import yaml

    sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "bench"))
    import b10_bag_qos

    from youbot_bag.recorded import RECORDED_TOPICS

    for way, in_channel, in_yaml in (("none", False, False), ("full", True, True), ("channel", True, False)):
        b10_bag_qos.write_bag(tmp_path / way, way)
        scan = mcap_scan.scan_mcap(source_mcap(tmp_path / way))
        offered = {topic: mcap_scan.offered_qos(scan.channel_metadata.get(cid, {}))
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
